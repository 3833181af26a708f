"""The converter page at ``/``: every representation of a rotation, a 3D view, offline.

The page is plain HTML, CSS and JavaScript kept beside this module
(``service/api/page/``) and served by the app itself under ``/page-assets``:
no framework, no CDN. Its script talks to the service's own API
(``POST /v1/rotations/convert``, and ``POST /v1/conventions/identify`` for
the convention finder), so what it shows is what curl gets. Its two
coordinate-system selectors list the named systems of :mod:`service.core.axes`,
written into index.html where it holds ``{{systems}}``, each option with its
letters; ``{{letters}}`` becomes each letter's word and direction, with which the 3D
view labels the axes and draws them as they point. The answer to
``GET /`` carries a Content-Security-Policy that lets the page reach its own
origin and nothing else (the headers every answer carries are added by
:mod:`service.runtime.headers`); ``/page-assets`` serves the page's CSS, script
and icon, not its template. Neither route is an operation of the spec.
"""

from __future__ import annotations

import html
import json
from importlib.resources import files
from pathlib import Path

from fastapi import FastAPI, Request
from fastapi.responses import HTMLResponse
from fastapi.staticfiles import StaticFiles
from starlette.exceptions import HTTPException
from starlette.responses import Response
from starlette.types import Scope

from ..core.axes import NAMED, axis_system

PAGE_URL = "/"
ASSETS_URL = "/page-assets"
#: The page reaches its own origin only: scripts, styles, images and fetches alike.
CONTENT_SECURITY_POLICY = (
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self'; "
    "connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'"
)
#: Where index.html names the app's root path (a proxy's prefix; empty by default).
ROOT_MARK = "{{root}}"
#: Where index.html lists the named coordinate systems, as <option>s.
SYSTEMS_MARK = "{{systems}}"
#: Where index.html holds each letter's word and direction (JSON).
LETTERS_MARK = "{{letters}}"
#: How the page writes the systems' names (a name not here is shown as it is spelled).
TITLES = {
    "ros": "ROS",
    "flu": "FLU",
    "frd": "FRD",
    "enu": "ENU",
    "ned": "NED",
    "opencv": "OpenCV",
    "opengl": "OpenGL",
    "unity": "Unity",
    "unreal": "Unreal",
    "blender": "Blender",
    "gltf": "glTF",
}
#: The families of systems, as the selectors group them.
FAMILIES = {"body": "A body, a camera, a model", "world": "The world"}


#: What /page-assets serves: the page's assets, never its template (index.html is served
#: at / only, filled in and with its policy).
ASSET_SUFFIXES = (".css", ".js", ".svg")


class PageAssets(StaticFiles):
    """The folder's files whose names end in :data:`ASSET_SUFFIXES`; anything else is 404."""

    async def get_response(self, path: str, scope: Scope) -> Response:
        if not path.endswith(ASSET_SUFFIXES):
            raise HTTPException(status_code=404)
        return await super().get_response(path, scope)


def page_directory() -> Path:
    """The folder holding index.html, page.css, page.js and the favicon."""
    return Path(str(files("service.api").joinpath("page")))


def system_label(name: str) -> str:
    """``"Unity — x right, y up, z forward (left-handed)"``."""
    system = axis_system(name)
    words = ", ".join(f"{axis} {word}" for axis, word in zip("xyz", system.words, strict=True))
    hand = "right-handed" if system.right_handed else "left-handed"
    return f"{TITLES.get(name, name)} — {words} ({hand})"


def system_options() -> str:
    """The named systems as <option>s, grouped by family; each option's data-letters
    spell it (x, y, z)."""
    groups = []
    for family, title in FAMILIES.items():
        options = [
            f'<option value="{html.escape(name)}" data-letters="{system.letters}">'
            f"{html.escape(system_label(name))}</option>"
            for name in NAMED
            if (system := axis_system(name)).family == family
        ]
        groups.append(f'<optgroup label="{title}">{"".join(options)}</optgroup>')
    return "".join(groups)


def letter_directions() -> dict[str, tuple[str, tuple[int, int, int]]]:
    """Each letter of a spelled system: its word and its unit vector in the family's
    reference system (FLU, ENU): ``{"F": ("forward", (1, 0, 0)), …}``."""
    spellings = ("FLU", "BRD", "ENU", "WSD")  # between them, every letter once
    return {
        letter: (word, row)
        for system in map(axis_system, spellings)
        for letter, word, row in zip(system.letters, system.words, system.rows, strict=True)
    }


def page_template(directory: Path) -> str:
    """index.html with the systems written in (the root path is the request's)."""
    template = (directory / "index.html").read_text(encoding="utf-8")
    letters = html.escape(json.dumps(letter_directions(), separators=(",", ":")), quote=True)
    return template.replace(SYSTEMS_MARK, system_options()).replace(LETTERS_MARK, letters)


def install_page(app: FastAPI) -> None:
    """Serve the converter page at ``/`` and its assets under ``/page-assets``."""
    directory = page_directory()
    template = page_template(directory)
    app.mount(ASSETS_URL, PageAssets(directory=directory), name="page-assets")

    @app.get(PAGE_URL, include_in_schema=False)
    async def converter_page(request: Request) -> HTMLResponse:
        # Behind a proxy that strips a prefix, links must carry it (ASGI root_path).
        root = html.escape(str(request.scope.get("root_path", "")).rstrip("/"), quote=True)
        return HTMLResponse(
            template.replace(ROOT_MARK, root),
            headers={
                "content-security-policy": CONTENT_SECURITY_POLICY,
                "cache-control": "no-cache",
            },
        )

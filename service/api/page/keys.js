// The converter page's API key: asked for when the service answers 401, kept in this
// tab only, sent as a header.
//
// Where the deployment sets API keys (ROTATION_API_KEYS_FILE), the page itself is
// open but the API is not. page.js sends its requests through rotationKeys.fetch:
// with a key held, it adds `Authorization: Bearer <key>`; on a 401 it shows a dialog
// with the service's detail, and with the key typed there sends the request again.
// The key is kept in sessionStorage (this tab, until it closes) or, where storage is
// refused, in memory; never in the address (a fragment is copied with links, and
// the page writes its form there). Cancel stops the asking until the page is loaded
// again, so that a visitor without a key is not asked at every keystroke.
(() => {
  "use strict";

  const STORE = "rotation-api-key";
  let memory = null;
  let declined = false;
  let asking = null;

  function held() {
    try { return sessionStorage.getItem(STORE) || memory; } catch (_) { return memory; }
  }

  function keep(key) {
    memory = key;
    try {
      if (key) sessionStorage.setItem(STORE, key);
      else sessionStorage.removeItem(STORE);
    } catch (_) { /* storage refused (a sandbox, a strict browser): memory only */ }
  }

  function withKey(init, key) {
    if (!key) return init;
    const headers = new Headers(init.headers || {});
    headers.set("Authorization", `Bearer ${key}`);
    return { ...init, headers };
  }

  function element(tag, attributes, text) {
    const made = document.createElement(tag);
    for (const [name, value] of Object.entries(attributes)) made.setAttribute(name, value);
    if (text) made.textContent = text;
    return made;
  }

  // The dialog, made once: a form with the detail, the key field, Use and Cancel.
  function dialog() {
    const existing = document.getElementById("key-dialog");
    if (existing) return existing;
    const box = element("dialog", { id: "key-dialog", "aria-labelledby": "key-title" });
    const form = element("form", { id: "key-form", novalidate: "" });
    const input = element("input", {
      id: "key-input", type: "password", autocomplete: "off", spellcheck: "false",
    });
    const use = element("button", { id: "key-use", type: "submit" }, "Use key");
    const cancel = element("button", { id: "key-cancel", type: "button" }, "Cancel");
    form.append(
      element("h2", { id: "key-title" }, "API key"),
      element("p", { id: "key-detail", role: "alert" }),
      element("label", { for: "key-input" }, "Key"),
      input,
      element("p", {}, "Kept in this tab only, and sent as an Authorization header."),
      use, cancel,
    );
    box.append(form);
    document.body.append(box);
    return box;
  }

  // The key the visitor types, or null for Cancel (or Escape).
  function ask(detail) {
    if (asking) return asking;
    const box = dialog();
    const input = document.getElementById("key-input");
    document.getElementById("key-detail").textContent = detail;
    input.value = "";
    asking = new Promise((resolve) => {
      const done = (key) => {
        box.removeEventListener("cancel", onCancel);
        document.getElementById("key-form").removeEventListener("submit", onSubmit);
        document.getElementById("key-cancel").removeEventListener("click", onCancel);
        if (box.open) box.close();
        asking = null;
        resolve(key);
      };
      const onSubmit = (event) => {
        event.preventDefault();
        const key = input.value.trim();
        if (key) done(key);
      };
      const onCancel = (event) => { event.preventDefault(); done(null); };
      box.addEventListener("cancel", onCancel);
      document.getElementById("key-form").addEventListener("submit", onSubmit);
      document.getElementById("key-cancel").addEventListener("click", onCancel);
    });
    box.showModal();
    input.focus();
    return asking;
  }

  async function problemDetail(response) {
    try { return (await response.clone().json()).detail || ""; } catch (_) { return ""; }
  }

  async function keyedFetch(url, init) {
    let key = held();
    let response = await fetch(url, withKey(init, key));
    while (response.status === 401 && !declined) {
      const detail = await problemDetail(response);
      if (key) keep(null);  // refused: no longer in force (rotated out, mistyped)
      key = await ask(detail || "The service asks for an API key.");
      if (key === null) {
        declined = true;
        break;
      }
      keep(key);
      response = await fetch(url, withKey(init, key));
    }
    return response;
  }

  window.rotationKeys = { fetch: keyedFetch };
})();

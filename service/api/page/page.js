// The converter page (served at /): no framework, no outside request.
//
// Every change of the form sends one POST /v1/rotations/convert that asks for
// every representation; the answer is shown as the API wrote it (JavaScript's
// Number-to-String is the shortest decimal that reads back as the same
// float64), the 3D view draws the body frame the rotation takes the reference
// frame to, and the address's fragment records the form, so that a link
// reproduces the conversion. The coordinate-system selectors send the
// rotation's axes (a Davenport rotation's system) and output.axes; the 3D view
// labels the axes with the words of the answer's system. The convention finder
// posts the pasted numbers and the input's rotation to POST /v1/conventions/identify.
(() => {
  "use strict";

  const ROOT = document.querySelector('meta[name="api-root"]').content;
  const CONVERT = `${ROOT}/v1/rotations/convert`;
  const IDENTIFY = `${ROOT}/v1/conventions/identify`;
  const KINDS = [
    "quaternion", "matrix", "axis_angle", "rotation_vector", "euler", "davenport", "mrp", "gibbs",
  ];
  const TAKES_DEGREES = new Set(["euler", "davenport", "axis_angle", "rotation_vector"]);
  const $ = (id) => document.getElementById(id);
  const form = $("input");

  // --- numbers ------------------------------------------------------------------------
  // A number the user typed is sent as typed (made a JSON number: "−1" -> "-1", ".5" ->
  // "0.5"), so that the request says exactly what was typed, even 1e400.
  class Raw {
    constructor(text) { this.text = text; }
  }
  const LOOSE_NUMBER = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;

  function jsonNumber(token) {
    const text = token.replace(/[\u2212\u2013]/g, "-");
    if (!LOOSE_NUMBER.test(text)) return null;
    const sign = text.startsWith("-") ? "-" : "";
    let body = text.replace(/^[+-]/, "");
    const [mantissa, exponent] = body.split(/(?=[eE])/);
    let [whole, fraction] = mantissa.split(".");
    whole = (whole || "0").replace(/^0+(?=\d)/, "");
    body = whole + (fraction ? `.${fraction}` : "") + (exponent || "");
    return sign + body;
  }

  /** The numbers of a text (commas, spaces, brackets, semicolons between them). */
  function numbers(text) {
    const tokens = text.split(/[\s,;[\]()]+/).filter((t) => t !== "");
    const found = [];
    for (const token of tokens) {
      const number = jsonNumber(token);
      if (number === null) return { bad: `“${token}” is not a number` };
      found.push(new Raw(number));
    }
    return { found };
  }

  /** Rows of three, when the count allows it; otherwise the flat list, for the API to judge. */
  function rowsOfThree(list) {
    if (list.length === 0 || list.length % 3 !== 0) return list;
    const rows = [];
    for (let i = 0; i < list.length; i += 3) rows.push(list.slice(i, i + 3));
    return rows;
  }

  function encode(value) {
    if (value instanceof Raw) return value.text;
    if (Array.isArray(value)) return `[${value.map(encode).join(", ")}]`;
    if (value !== null && typeof value === "object") {
      return `{${Object.entries(value).map(([k, v]) => `${JSON.stringify(k)}: ${encode(v)}`).join(", ")}}`;
    }
    return JSON.stringify(value);
  }

  /** A float64 as the shortest decimal that reads back as itself (−0 kept). */
  function show(n) {
    return Object.is(n, -0) ? "-0" : String(n);
  }

  function shownJSON(value) {
    if (typeof value === "number") return show(value);
    if (Array.isArray(value)) return `[${value.map(shownJSON).join(", ")}]`;
    if (value !== null && typeof value === "object") {
      return `{${Object.entries(value).map(([k, v]) => `${JSON.stringify(k)}: ${shownJSON(v)}`).join(", ")}}`;
    }
    return JSON.stringify(value);
  }

  // --- the form -----------------------------------------------------------------------
  const radio = (name) => form.querySelector(`input[name="${name}"]:checked`).value;
  const flag = (name) => radio(name) === "true";

  function setRadio(name, value) {
    const input = form.querySelector(`input[name="${name}"][value="${String(value)}"]`);
    if (input) input.checked = true;
  }

  /** Each input type: what it sends, and which field each pointer of an answer names. */
  const TYPES = {
    quaternion: {
      build(read) {
        const rotation = { type: "quaternion", [radio("q_order")]: read("quaternion") };
        if (radio("q_algebra") === "jpl") rotation.algebra = "jpl";
        return rotation;
      },
      fields: { wxyz: "quaternion", xyzw: "quaternion", algebra: "algebra" },
    },
    matrix: {
      build(read) {
        const rotation = { type: "matrix", matrix: rowsOfThree(read("matrix")) };
        if ($("in-orthonormalize").checked) rotation.orthonormalize = true;
        return rotation;
      },
      fields: { matrix: "matrix", orthonormalize: "matrix" },
    },
    euler: {
      build(read) {
        return {
          type: "euler", sequence: $("in-sequence").value.trim(), angles: read("angles"),
          intrinsic: flag("intrinsic"),
        };
      },
      fields: { sequence: "sequence", angles: "angles", intrinsic: "sequence" },
    },
    davenport: {
      build(read) {
        return {
          type: "davenport", axes: rowsOfThree(read("axes")), angles: read("d-angles"),
          intrinsic: flag("d_intrinsic"),
        };
      },
      fields: { axes: "axes", angles: "d-angles", intrinsic: "axes" },
    },
    axis_angle: {
      build(read, complain) {
        const angle = read("angle");
        if (angle.length > 1) complain("angle", "one number: the angle");
        return { type: "axis_angle", axis: read("axis"), angle: angle[0] };
      },
      fields: { axis: "axis", angle: "angle" },
    },
    rotation_vector: {
      build(read) { return { type: "rotation_vector", vector: read("vector") }; },
      fields: { vector: "vector" },
    },
    mrp: {
      build(read) { return { type: "mrp", mrp: read("mrp") }; },
      fields: { mrp: "mrp" },
    },
    gibbs: {
      build(read) { return { type: "gibbs", gibbs: read("gibbs") }; },
      fields: { gibbs: "gibbs" },
    },
  };

  // --- coordinate systems -------------------------------------------------------------
  // The selectors' options are the service's named systems (written into the page by
  // the server, each with its letters); "letters" is a system spelled by hand. LETTERS:
  // each letter's word and direction in its family's reference system (FLU or ENU).
  const OWN = "letters";
  const LETTERS = JSON.parse($("systems").dataset.letters);

  /** The field a rotation names its system in: a Davenport rotation's axes are its turns'. */
  const systemKey = (type) => (type === "davenport" ? "system" : "axes");

  /** What a selector ("system" or "out-system") sends: null for none, or a spelling. */
  function chosenSystem(field, complain) {
    const select = systemSelect(field);
    if (select.disabled || select.value === "") return null;
    if (select.value !== OWN) return select.value;
    const letters = $(`${select.id}-letters`).value.trim();
    if (letters === "") complain(field, "type three letters here, such as RDF");
    return letters;
  }

  const systemSelect = (field) => $(field === "system" ? "in-system" : "out-system");

  /** The control a selector's error marks: its letters when spelled by hand. */
  function systemControl(field) {
    const select = systemSelect(field);
    return select.value === OWN ? $(`${select.id}-letters`) : select;
  }

  /** Show the letters where they are chosen; the answer's system takes the input's. */
  function showSystems() {
    for (const select of [$("in-system"), $("out-system")]) {
      if (select.selectedIndex < 0) select.selectedIndex = 0; // an unknown name in a link
    }
    const none = $("in-system").value === "";
    if (none) $("out-system").value = "";
    $("out-system").disabled = none;
    for (const select of [$("in-system"), $("out-system")]) {
      $(`${select.id}-own`).hidden = select.value !== OWN;
    }
  }

  const namedOption = (name) => $("in-system").querySelector(
    `option[value="${CSS.escape(name.toLowerCase())}"][data-letters]`);

  /** A system's x, y and z, each its word and direction, from its name or letters (null:
   * none the page knows; the service says why). */
  function systemAxes(name) {
    const option = namedOption(name);
    const letters = (option ? option.dataset.letters : name.toUpperCase()).split("");
    const axes = letters.map((letter) => LETTERS[letter]);
    return axes.length === 3 && axes.every(Boolean) ? axes.map(([word, vector]) => ({ word, vector })) : null;
  }

  /** How the answer's system reads: its option's label, or its letters' words. */
  function systemText(name) {
    const option = namedOption(name);
    if (option) return option.textContent;
    const axes = systemAxes(name);
    return axes ? `${name} — ${axes.map((axis, i) => `${"xyz"[i]} ${axis.word}`).join(", ")}` : name;
  }

  /** Select the system a rotation loaded into the form names; the answer then takes it. */
  function loadSystem(name) {
    const select = $("in-system");
    const option = namedOption(name);
    select.value = option ? option.value : OWN;
    if (!option) $("in-system-letters").value = name;
    $("out-system").value = "";
    showSystems();
  }

  /** The request the form describes, and the problems found before sending it. */
  function request() {
    const type = $("in-type").value;
    const problems = [];
    const complain = (field, detail) => problems.push({ field, detail });
    const read = (field) => {
      const input = $(`in-${field}`);
      const { found, bad } = numbers(input.value);
      if (bad) complain(field, bad);
      else if (found.length === 0) complain(field, "enter numbers here");
      return found || [];
    };
    const rotation = TYPES[type].build(read, complain);
    if (TAKES_DEGREES.has(type)) rotation.degrees = flag("in_degrees");
    const system = chosenSystem("system", complain);
    if (system !== null) rotation[systemKey(type)] = system;
    const { found: axes, bad } = numbers($("out-axes").value);
    if (bad) problems.push({ field: "out-axes", detail: bad });
    const body = {
      rotation,
      convention: radio("convention"),
      output: {
        include: KINDS.slice(),
        degrees: flag("out_degrees"),
        quaternion_order: radio("out_order"),
        quaternion_algebra: radio("out_algebra"),
        euler: { sequence: $("out-sequence").value.trim(), intrinsic: flag("out_intrinsic") },
        davenport: { axes: rowsOfThree(axes || []), intrinsic: flag("out_d_intrinsic") },
      },
    };
    const answerSystem = chosenSystem("out-system", complain);
    if (system !== null && answerSystem !== null) body.output.axes = answerSystem;
    return { body, problems };
  }

  function showType() {
    const type = $("in-type").value;
    for (const set of form.querySelectorAll("fieldset.rep")) set.hidden = set.dataset.type !== type;
    $("in-units").hidden = !TAKES_DEGREES.has(type);
  }

  // --- errors at their fields ---------------------------------------------------------
  const GENERAL = "general";

  /** The field (its error element is err-<field>) a JSON pointer of a 422 names. */
  function fieldOf(pointer, detail) {
    const parts = pointer.split("/").slice(1);
    if (parts[0] === "rotation") {
      if (parts.length === 1 || parts[1] === "type") return "type";
      if (parts[1] === systemKey($("in-type").value)) return "system";
      if (parts[1] === "degrees") return "degrees";
      return TYPES[$("in-type").value].fields[parts[1]] || "type";
    }
    if (parts[0] === "convention") return "convention";
    if (parts[0] === "output") {
      if (parts[1] === "axes") return "out-system";
      if (parts[1] === "euler") return "out-sequence";
      if (parts[1] === "davenport") return "out-axes";
      if (parts[1] === "include" && /gibbs/i.test(detail)) return "out-gibbs";
    }
    return GENERAL;
  }

  function clearErrors(scope) {
    for (const element of scope.querySelectorAll(".error")) element.textContent = "";
    for (const input of scope.querySelectorAll('[aria-invalid="true"]')) input.removeAttribute("aria-invalid");
  }

  function showError(field, detail) {
    const element = $(`err-${field}`) || $("err-general");
    element.textContent = element.textContent ? `${element.textContent} ${detail}` : detail;
    const input = field === "system" || field === "out-system" ? systemControl(field)
      : $(`in-${field}`) || $(field);
    if (input && input.matches("input, textarea, select")) input.setAttribute("aria-invalid", "true");
  }

  // --- converting ---------------------------------------------------------------------
  let latest = 0;
  let inFlight = null;
  // busy: a conversion is due or under way; settled: how many have finished (for tests).
  const state = {
    answer: null, sent: null, busy: false, settled: 0, finderSent: null, finding: false,
  };

  function finished(mine) {
    if (mine !== latest) return;
    state.busy = false;
    state.settled += 1;
  }

  async function post(url, text, signal) {
    // Through keys.js where it loaded: it adds the API key, and asks for one on a 401.
    const send = window.rotationKeys ? window.rotationKeys.fetch : fetch;
    const response = await send(url, {
      method: "POST", headers: { "Content-Type": "application/json" }, body: text, signal,
    });
    const raw = await response.text();
    let json = null;
    try { json = JSON.parse(raw); } catch (_) { json = { detail: raw }; }
    return { status: response.status, json };
  }

  function halfTurnGibbs(answer) {
    const errors = (answer.json && answer.json.errors) || [];
    return answer.status === 422 && errors.length === 1 && errors[0].pointer === "/output/include"
      && /gibbs/i.test(errors[0].detail);
  }

  async function convert() {
    writeHash();
    state.busy = true;
    const mine = ++latest;
    const { body, problems } = request();
    if (inFlight) inFlight.abort();
    inFlight = new AbortController();
    clearErrors(form);
    $("err-out-gibbs").textContent = "";
    if (problems.length) {
      for (const problem of problems) showError(problem.field, problem.detail);
      stale("Fix the marked field to see the outputs.");
      finished(mine);
      return;
    }
    $("outputs").setAttribute("aria-busy", "true");
    let text = encode(body);
    let gibbsProblem = null;
    try {
      let answer = await post(CONVERT, text, inFlight.signal);
      if (halfTurnGibbs(answer)) {
        // A half turn has no finite Gibbs vector: say so there, and show the rest.
        gibbsProblem = answer.json.errors[0].detail;
        body.output.include = KINDS.filter((kind) => kind !== "gibbs");
        text = encode(body);
        answer = await post(CONVERT, text, inFlight.signal);
      }
      if (mine !== latest) return;
      state.sent = text;
      showCurl(text);
      if (answer.status === 200) {
        state.answer = answer.json.rotation;
        render(answer.json.rotation, body.convention, gibbsProblem);
      } else {
        const errors = answer.json.errors || [{ pointer: "", detail: answer.json.detail || `HTTP ${answer.status}` }];
        for (const error of errors) showError(fieldOf(error.pointer, error.detail), error.detail);
        stale("The service did not accept this input: see the message at the field.");
      }
    } catch (error) {
      if (error.name === "AbortError") return;
      showError(GENERAL, `The service could not be reached: ${error.message}`);
      stale("No answer.");
    } finally {
      if (mine === latest) $("outputs").setAttribute("aria-busy", "false");
      finished(mine);
    }
  }

  let timer = 0;
  function soon() {
    clearTimeout(timer);
    state.busy = true;
    timer = setTimeout(convert, 200);
  }

  function stale(message) {
    state.answer = null;
    document.body.dataset.state = "error";
    for (const card of document.querySelectorAll(".card")) card.classList.add("stale");
    $("scene").classList.add("stale");
    $("status").textContent = message;
    $("answer-system").textContent = "";
  }

  // --- showing the answer -------------------------------------------------------------
  function numberRow(values, names) {
    const row = document.createElement("div");
    row.className = "numbers";
    values.forEach((value, i) => {
      const cell = document.createElement("span");
      cell.className = "cell";
      if (names) {
        const name = document.createElement("span");
        name.className = "name";
        name.textContent = names[i];
        cell.append(name);
      }
      const number = document.createElement("span");
      number.className = "num";
      number.textContent = show(value);
      cell.append(number);
      row.append(cell);
    });
    return row;
  }

  function fill(kind, label, rows, copy, lock) {
    const card = document.querySelector(`.card[data-output="${kind}"]`);
    card.classList.remove("stale");
    card.hidden = false;
    const labelElement = card.querySelector('[data-part="label"]');
    if (labelElement) labelElement.textContent = label;
    const value = card.querySelector('[data-part="value"]');
    value.replaceChildren(...rows);
    card.dataset.copy = copy;
    const lockElement = card.querySelector('[data-part="lock"]');
    if (lockElement) lockElement.hidden = !lock;
    card.dataset.gimbalLock = String(Boolean(lock));
  }

  function render(result, convention, gibbsProblem) {
    const unit = result.degrees ? "°" : " rad";
    const order = "wxyz" in result.quaternion ? "wxyz" : "xyzw";
    const q = result.quaternion[order];
    fill("quaternion", `${order} · ${result.quaternion.algebra === "jpl" ? "JPL" : "Hamilton"}`,
      [numberRow(q, order.split(""))], shownJSON(q));
    const entries = (i) => [1, 2, 3].map((j) => `r${i + 1}${j}`);
    fill("matrix", convention, result.matrix.map((row, i) => numberRow(row, entries(i))),
      shownJSON(result.matrix));
    const aa = result.axis_angle;
    const angle = numberRow([aa.angle], [`angle${unit}`]);
    fill("axis_angle", "", [numberRow(aa.axis, ["x", "y", "z"]), angle], shownJSON(aa));
    fill("rotation_vector", "", [numberRow(result.rotation_vector, ["x", "y", "z"])],
      shownJSON(result.rotation_vector));
    const e = result.euler;
    fill("euler", `${e.sequence} · ${e.intrinsic ? "intrinsic" : "extrinsic"}`,
      [numberRow(e.angles, e.sequence.split("").map((axis) => `${axis}${unit}`))],
      shownJSON(e.angles), e.gimbal_lock);
    const d = result.davenport;
    fill("davenport", `about ${d.axes.map((axis) => `[${axis.map(show).join(", ")}]`).join(", ")} · ${d.intrinsic ? "intrinsic" : "extrinsic"}`,
      [numberRow(d.angles, ["1st", "2nd", "3rd"].map((n) => `${n}${unit}`))], shownJSON(d.angles), d.gimbal_lock);
    fill("mrp", "", [numberRow(result.mrp, ["p1", "p2", "p3"])], shownJSON(result.mrp));
    if (result.gibbs) {
      fill("gibbs", "", [numberRow(result.gibbs, ["g1", "g2", "g3"])], shownJSON(result.gibbs));
    } else {
      fill("gibbs", "", [], "");
      document.querySelector('.card[data-output="gibbs"]').classList.add("stale");
      $("err-out-gibbs").textContent = gibbsProblem || "";
    }
    document.body.dataset.state = "ok";
    $("scene").classList.remove("stale");
    const locked = e.gimbal_lock || d.gimbal_lock;
    $("status").textContent = locked ? "Converted. Gimbal lock: the first and third angles are ill-conditioned." : "Converted.";
    $("answer-system").textContent = result.axes ? `Written in ${systemText(result.axes)}.` : "";
    view.show(bodyAxes(result.matrix, convention), result.axes ? systemAxes(result.axes) : null);
  }

  /** The body frame's axes in the reference frame: the columns of the active matrix, which
   * are the rows of the passive one (the frame transformation is its transpose). */
  function bodyAxes(matrix, convention) {
    if (convention === "passive") return matrix.map((row) => row.slice());
    return [0, 1, 2].map((j) => matrix.map((row) => row[j]));
  }

  // --- copying ------------------------------------------------------------------------
  async function copy(text, what) {
    try {
      await navigator.clipboard.writeText(text);
    } catch (_) {
      const area = document.createElement("textarea");
      area.value = text;
      document.body.append(area);
      area.select();
      document.execCommand("copy");
      area.remove();
    }
    document.body.dataset.copied = text;
    $("status").textContent = `Copied ${what}.`;
  }

  // The command is pasted into terminals, and a link sets the fields it carries: it holds
  // printable ASCII only (a DEL or a C1 control, pasted without bracketed paste, edits the
  // line: it could end the quotes early), and each word is single-quoted.
  /** JSON text with every character outside printable ASCII, and the single quote, written
   * as a \uXXXX escape: the same JSON (such characters stand only inside its strings). */
  const asciiJSON = (text) => text.replace(/[^\x20-\x26\x28-\x7e]/g,
    (c) => `\\u${c.charCodeAt(0).toString(16).padStart(4, "0")}`);
  /** A word for a POSIX shell: single-quoted, each quote in it closed, escaped, reopened. */
  const shellWord = (text) => `'${text.replace(/'/g, "'\\''")}'`;

  function curl(text) {
    const url = new URL(CONVERT, window.location.href).href
      .replace(/[^\x21-\x26\x28-\x7e]/g, (c) => (c === "'" ? "%27" : encodeURIComponent(c)));
    return `curl -s ${shellWord(url)} -H 'Content-Type: application/json' \\\n  -d ${shellWord(asciiJSON(text))}`;
  }

  function showCurl(text) { $("curl").textContent = curl(text); }

  // --- the address holds the state ----------------------------------------------------
  function controls() {
    return [...form.elements].filter((element) => element.name && !element.closest("[hidden]"));
  }

  function writeHash() {
    const params = new URLSearchParams();
    for (const element of controls()) {
      if (element.type === "radio") { if (element.checked) params.set(element.name, element.value); }
      else if (element.type === "checkbox") params.set(element.name, String(element.checked));
      else params.set(element.name, element.value);
    }
    history.replaceState(null, "", `#${params}`);
  }

  /** The form as a link left it. Only the form's own names are read, and only values
   * they can hold: a choice (radio, checkbox, option) the form does not offer is ignored,
   * and the field keeps its default; a text field takes any text (its error is shown at it). */
  function readHash() {
    const params = new URLSearchParams(window.location.hash.slice(1));
    for (const element of form.elements) {
      if (!element.name || !params.has(element.name)) continue;
      const value = params.get(element.name);
      if (element.type === "radio") {
        if (element.value === value) element.checked = true;
      } else if (element.type === "checkbox") {
        if (value === "true" || value === "false") element.checked = value === "true";
      } else if (element.tagName === "SELECT") {
        if ([...element.options].some((option) => option.value === value)) element.value = value;
      } else if (element.tagName === "TEXTAREA" || element.type === "text") {
        element.value = value;
      }
    }
    showType();
    showSystems();
  }

  // --- loading a rotation into the form (a type switch, the finder's "use this") -------
  const list = (values) => values.map(shownJSON).join(", ");
  const lines = (rows) => rows.map(list).join("\n");

  function load(rotation) {
    $("in-type").value = rotation.type;
    const system = rotation[systemKey(rotation.type)];
    if (typeof system === "string") loadSystem(system);
    if ("degrees" in rotation) setRadio("in_degrees", rotation.degrees);
    switch (rotation.type) {
      case "quaternion": {
        const order = "xyzw" in rotation ? "xyzw" : "wxyz";
        setRadio("q_order", order);
        setRadio("q_algebra", rotation.algebra || "hamilton");
        $("in-quaternion").value = list(rotation[order]);
        break;
      }
      case "matrix":
        $("in-matrix").value = lines(rotation.matrix);
        $("in-orthonormalize").checked = Boolean(rotation.orthonormalize);
        break;
      case "euler":
        $("in-sequence").value = rotation.sequence;
        setRadio("intrinsic", rotation.intrinsic);
        $("in-angles").value = list(rotation.angles);
        break;
      case "davenport":
        $("in-axes").value = lines(rotation.axes);
        setRadio("d_intrinsic", rotation.intrinsic);
        $("in-d-angles").value = list(rotation.angles);
        break;
      case "axis_angle":
        $("in-axis").value = list(rotation.axis);
        $("in-angle").value = shownJSON(rotation.angle);
        break;
      case "rotation_vector": $("in-vector").value = list(rotation.vector); break;
      case "mrp": $("in-mrp").value = list(rotation.mrp); break;
      case "gibbs": $("in-gibbs").value = list(rotation.gibbs); break;
      default: break;
    }
    showType();
  }

  /** The last answer as a rotation of another type: switching keeps the rotation (in the
   * answer's system, which the input then takes). */
  function asRotation(type, result) {
    const rotation = representation(type, result);
    if (rotation && result.axes) rotation[systemKey(type)] = result.axes;
    return rotation;
  }

  function representation(type, result) {
    const degrees = result.degrees;
    switch (type) {
      case "quaternion": return { type, ...result.quaternion };
      case "matrix": return { type, matrix: result.matrix };
      case "euler": return { type, sequence: result.euler.sequence, intrinsic: result.euler.intrinsic, angles: result.euler.angles, degrees };
      case "davenport": return { type, axes: result.davenport.axes, intrinsic: result.davenport.intrinsic, angles: result.davenport.angles, degrees };
      case "axis_angle": return { type, axis: result.axis_angle.axis, angle: result.axis_angle.angle, degrees };
      case "rotation_vector": return { type, vector: result.rotation_vector, degrees };
      case "mrp": return { type, mrp: result.mrp };
      case "gibbs": return result.gibbs ? { type, gibbs: result.gibbs } : null;
      default: return null;
    }
  }

  // --- the 3D view --------------------------------------------------------------------
  const view = (() => {
    const canvas = $("scene");
    const context = canvas.getContext("2d");
    const HOME = { yaw: 35, pitch: 22 };
    const camera = { ...HOME };
    let axes = [[1, 0, 0], [0, 1, 0], [0, 0, 1]];
    let labels = ["x", "y", "z"];
    // The scene is drawn in the reference system of the answer's family (FLU for a body,
    // ENU for the world; plain x, y, z when it names none), so that up is up on the
    // screen: shown[i] is where the system's axis i points in it (a left-handed system
    // looks left-handed). craft: the aircraft's forward, left and up there.
    const IDENTITY = [[1, 0, 0], [0, 1, 0], [0, 0, 1]];
    let shown = IDENTITY;
    let craft = IDENTITY;
    const COLOURS = ["#d62728", "#2ca02c", "#1f5fd6"];
    const rad = Math.PI / 180;

    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
    const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
    const unit = (a) => scale(a, 1 / Math.hypot(...a));

    /** The aircraft, in body coordinates: x forward, y to the left wing, z up the fin. */
    const box = (x0, x1, y0, y1, z0, z1) => {
      const p = (x, y, z) => [x, y, z];
      return [
        [p(x0, y0, z1), p(x1, y0, z1), p(x1, y1, z1), p(x0, y1, z1)], // top
        [p(x0, y0, z0), p(x0, y1, z0), p(x1, y1, z0), p(x1, y0, z0)], // bottom
        [p(x0, y0, z0), p(x1, y0, z0), p(x1, y0, z1), p(x0, y0, z1)],
        [p(x0, y1, z0), p(x0, y1, z1), p(x1, y1, z1), p(x1, y1, z0)],
        [p(x0, y0, z0), p(x0, y0, z1), p(x0, y1, z1), p(x0, y1, z0)],
      ];
    };
    const AIRCRAFT = [
      ...box(-0.75, 0.55, -0.09, 0.09, -0.09, 0.09).map((f) => ({ face: f, fill: "#c9ced6" })),
      // the nose: a pyramid to x = 0.9
      ...[[[0.55, -0.09, 0.09], [0.55, 0.09, 0.09]], [[0.55, 0.09, 0.09], [0.55, 0.09, -0.09]],
        [[0.55, 0.09, -0.09], [0.55, -0.09, -0.09]], [[0.55, -0.09, -0.09], [0.55, -0.09, 0.09]]]
        .map(([a, b]) => ({ face: [a, b, [0.9, 0, 0]], fill: "#e2a33b" })),
      { face: [[0.25, 0, 0], [-0.15, 0.85, 0], [-0.3, 0.85, 0], [-0.2, 0, 0], [-0.3, -0.85, 0], [-0.15, -0.85, 0]], top: "#9fb4d8", under: "#5b6b86" },
      { face: [[-0.55, 0, 0], [-0.72, 0.32, 0], [-0.8, 0.32, 0], [-0.75, 0, 0], [-0.8, -0.32, 0], [-0.72, -0.32, 0]], top: "#9fb4d8", under: "#5b6b86" },
      { face: [[-0.5, 0, 0.09], [-0.72, 0, 0.42], [-0.8, 0, 0.42], [-0.75, 0, 0.09]], fill: "#7f93c9" },
    ];

    function eye() {
      const [y, p] = [camera.yaw * rad, camera.pitch * rad];
      return scale([Math.cos(p) * Math.cos(y), Math.cos(p) * Math.sin(y), Math.sin(p)], 6);
    }

    function projector() {
      const e = eye();
      const forward = unit(scale(e, -1));
      const right = unit(cross(forward, [0, 0, 1]));
      const up = cross(right, forward);
      const { width, height } = canvas;
      const focal = Math.min(width, height) * 2.1;
      return (point) => {
        const rel = add(point, scale(e, -1));
        const depth = dot(rel, forward);
        return [width / 2 + (focal * dot(rel, right)) / depth, height * 0.52 - (focal * dot(rel, up)) / depth, depth];
      };
    }

    const combine = (basis, p) => add(add(scale(basis[0], p[0]), scale(basis[1], p[1])), scale(basis[2], p[2]));
    /** A vector written in the system, drawn: the signed permutation's own inverse is its transpose. */
    const drawn = (p) => combine(shown, p);
    const inSystem = (p) => shown.map((axis) => dot(axis, p));
    /** A point of the aircraft (x forward, y left, z up), where the body frame carries it. */
    const carried = (p) => drawn(combine(axes, inSystem(combine(craft, p))));

    /** The aircraft in a system's reference: a body's own forward and up; in the world, it
     * flies along the system's first horizontal axis. */
    function aircraftIn(system) {
      if (!system || system.some((axis) => axis.word === "forward" || axis.word === "back")) return IDENTITY;
      const { vector: forward } = system.find((axis) => axis.vector[2] === 0);
      const up = [0, 0, 1];
      return [forward, cross(up, forward), up];
    }

    function arrow(project, to, colour, width, label, dashed) {
      const [x0, y0] = project([0, 0, 0]);
      const [x1, y1] = project(to);
      context.strokeStyle = colour;
      context.fillStyle = colour;
      context.lineWidth = width;
      context.setLineDash(dashed ? [6 * devicePixelRatio, 5 * devicePixelRatio] : []);
      context.beginPath();
      context.moveTo(x0, y0);
      context.lineTo(x1, y1);
      context.stroke();
      context.setLineDash([]);
      const angle = Math.atan2(y1 - y0, x1 - x0);
      const head = 10 * devicePixelRatio;
      context.beginPath();
      context.moveTo(x1, y1);
      context.lineTo(x1 - head * Math.cos(angle - 0.4), y1 - head * Math.sin(angle - 0.4));
      context.lineTo(x1 - head * Math.cos(angle + 0.4), y1 - head * Math.sin(angle + 0.4));
      context.closePath();
      context.fill();
      const [lx, ly] = project(scale(to, 1.12));
      context.font = `${Math.round(14 * devicePixelRatio)}px system-ui, sans-serif`;
      context.textAlign = "center";
      context.textBaseline = "middle";
      context.fillText(label, lx, ly);
    }

    function draw() {
      const size = canvas.clientWidth || 480;
      const ratio = window.devicePixelRatio || 1;
      const width = Math.round(size * ratio);
      const height = Math.round(size * (size < 500 ? 0.8 : 0.56) * ratio); // a phone: taller
      if (canvas.width !== width || canvas.height !== height) {
        canvas.width = width;
        canvas.height = height;
      }
      context.clearRect(0, 0, width, height);
      const project = projector();
      // the reference frame's xy plane, as a faint grid
      context.strokeStyle = "rgba(120, 120, 120, 0.18)";
      context.lineWidth = ratio;
      for (let i = -3; i <= 3; i += 1) {
        for (const [a, b] of [[[i / 2, -1.5, 0], [i / 2, 1.5, 0]], [[-1.5, i / 2, 0], [1.5, i / 2, 0]]]) {
          const [ax, ay] = project(a);
          const [bx, by] = project(b);
          context.beginPath();
          context.moveTo(ax, ay);
          context.lineTo(bx, by);
          context.stroke();
        }
      }
      ["x₀", "y₀", "z₀"].forEach((label, i) => {
        arrow(project, scale(shown[i], 1.55), "rgba(110, 110, 110, 0.55)", 1.5 * ratio, label, true);
      });
      const e = eye();
      const fin = carried([0, 0, 1]);
      const faces = AIRCRAFT.map((part) => {
        const world = part.face.map(carried);
        const screen = world.map(project);
        const depth = screen.reduce((sum, p) => sum + p[2], 0) / screen.length;
        const normal = cross(add(world[1], scale(world[0], -1)), add(world[2], scale(world[0], -1)));
        const facing = dot(normal, add(e, scale(world[0], -1))) > 0;
        const fill = part.fill || (facing === (dot(normal, fin) > 0) ? part.top : part.under);
        return { screen, depth, fill };
      }).sort((a, b) => b.depth - a.depth);
      context.globalAlpha = 0.9;
      for (const { screen, fill } of faces) {
        context.beginPath();
        screen.forEach(([x, y], i) => (i ? context.lineTo(x, y) : context.moveTo(x, y)));
        context.closePath();
        context.fillStyle = fill;
        context.fill();
        context.strokeStyle = "rgba(40, 45, 55, 0.55)";
        context.lineWidth = ratio;
        context.stroke();
      }
      context.globalAlpha = 1;
      labels.forEach((label, i) => arrow(project, scale(drawn(axes[i]), 1.25), COLOURS[i], 3 * ratio, label, false));
      canvas.dataset.camera = JSON.stringify([camera.yaw, camera.pitch]);
    }

    function describe() {
      const r = (v) => v.map((n) => Math.round(n * 1000) / 1000).join(", ");
      const along = labels.map((label, i) => `${label} along (${r(axes[i])})`).join(", ");
      canvas.setAttribute("aria-label", `3D view. Body frame in the reference frame: ${along}.`);
    }

    let dragging = null;
    canvas.addEventListener("pointerdown", (event) => {
      dragging = { x: event.clientX, y: event.clientY };
      canvas.setPointerCapture(event.pointerId);
    });
    canvas.addEventListener("pointermove", (event) => {
      if (!dragging) return;
      camera.yaw -= (event.clientX - dragging.x) * 0.5;
      camera.pitch = Math.max(-89, Math.min(89, camera.pitch + (event.clientY - dragging.y) * 0.5));
      dragging = { x: event.clientX, y: event.clientY };
      draw();
    });
    const release = () => { dragging = null; };
    canvas.addEventListener("pointerup", release);
    canvas.addEventListener("pointercancel", release);
    canvas.addEventListener("keydown", (event) => {
      const steps = { ArrowLeft: [-5, 0], ArrowRight: [5, 0], ArrowUp: [0, 5], ArrowDown: [0, -5] };
      if (event.key === "Home") Object.assign(camera, HOME);
      else if (steps[event.key]) {
        camera.yaw += steps[event.key][0];
        camera.pitch = Math.max(-89, Math.min(89, camera.pitch + steps[event.key][1]));
      } else return;
      event.preventDefault();
      draw();
    });
    window.addEventListener("resize", draw);

    return {
      /** The body axes in the reference frame; system: the answer's axes (each its word
       * and direction, as systemAxes gives them), or null. */
      show(newAxes, system) {
        axes = newAxes;
        labels = system ? system.map((axis, i) => `${"xyz"[i]} ${axis.word}`) : ["x", "y", "z"];
        shown = system ? system.map((axis) => axis.vector) : IDENTITY;
        craft = aircraftIn(system);
        canvas.dataset.bodyAxes = JSON.stringify(axes);
        canvas.dataset.axisLabels = JSON.stringify(labels);
        describe();
        draw();
      },
      draw,
    };
  })();

  // --- the convention finder ----------------------------------------------------------
  async function find() {
    const finder = $("finder");
    clearErrors(finder);
    $("finder-summary").textContent = "";
    $("finder-matches").replaceChildren();
    $("finder-second").hidden = true;
    const { found, bad } = numbers($("finder-numbers").value);
    if (bad || found.length === 0) {
      showError("finder-numbers", bad || "paste 3, 4 or 9 numbers here");
      return;
    }
    const { body: converting, problems } = request();
    if (problems.length) {
      showError("finder", "Fix the input above first: it is the pose the numbers should describe.");
      return;
    }
    const body = { numbers: found, known: converting.rotation };
    if ($("finder-kind").value) body.kind = $("finder-kind").value;
    finder.setAttribute("aria-busy", "true");
    state.finding = true;
    state.finderSent = encode(body);
    try {
      const answer = await post(IDENTIFY, state.finderSent);
      if (answer.status === 404) {
        showError("finder", "This server has no convention finder (POST /v1/conventions/identify answered 404).");
      } else if (answer.status !== 200) {
        const errors = answer.json.errors || [{ pointer: "", detail: answer.json.detail }];
        for (const { pointer, detail } of errors) {
          if (pointer.startsWith("/numbers")) showError("finder-numbers", detail);
          else if (pointer.startsWith("/known")) showError("finder", `The input above: ${detail}`);
          else showError("finder", detail);
        }
      } else {
        showMatches(answer.json);
      }
    } catch (error) {
      showError("finder", `The service could not be reached: ${error.message}`);
    } finally {
      finder.setAttribute("aria-busy", "false");
      state.finding = false;
    }
  }

  /** The finder's rotation objects are for the default, active convention; a matrix is
   * loaded transposed where the page is passive, so that it means the same rotation. */
  function useReading(rotation) {
    if (rotation.type === "matrix" && radio("convention") === "passive") {
      load({ ...rotation, matrix: [0, 1, 2].map((j) => rotation.matrix.map((row) => row[j])) });
    } else {
      load(rotation);
    }
    convert();
    $("in-type").focus();
  }

  function button(text, label, action) {
    const element = document.createElement("button");
    element.type = "button";
    element.textContent = text;
    element.setAttribute("aria-label", label);
    element.addEventListener("click", action);
    return element;
  }

  function showMatches(result) {
    const matches = result.matches || [];
    const shown = matches.length ? matches : result.nearest || [];
    const parts = [
      matches.length
        ? (matches.length === 1 ? "1 reading of the numbers gives the input's rotation"
          : `${matches.length} readings of the numbers give the input's rotation`)
        : "No reading of the numbers gives the input's rotation; the nearest are below",
      `(of ${result.tried} tried).`,
    ];
    if (result.tied) parts.push("These numbers cannot tell the readings apart.");
    else if (matches.length && typeof result.margin === "number") {
      // The service's margin: how many tolerances away the next reading misses.
      parts.push(`The next reading misses by ${show(result.margin)} times its tolerance.`);
    }
    if (result.advice) parts.push(result.advice);
    // Hints as a list (the service's) or one string.
    parts.push(...[].concat(result.hints || [], result.hint || []));
    $("finder-summary").textContent = parts.join(" ");
    const items = shown.map((match) => {
      const item = document.createElement("li");
      item.className = matches.length ? "match" : "match nearest";
      const text = document.createElement("span");
      text.className = "description";
      text.textContent = match.description;
      const residual = document.createElement("span");
      residual.className = "residual";
      const tolerance = match.tolerance ?? result.tolerance;
      residual.textContent = `residual ${show(match.residual)} rad`
        + (tolerance === undefined ? "" : ` (tolerance ${show(tolerance)} rad)`);
      const use = button("Use this", `Use this reading: ${match.description}`, () => useReading(match.rotation));
      item.append(text, " ", residual, " ", use);
      return item;
    });
    $("finder-matches").replaceChildren(...items);
    const second = $("finder-second");
    second.hidden = !result.second_pose;
    second.replaceChildren();
    if (result.second_pose) {
      second.append("Have the other tool print a second pose, then find again: ",
        button("Use the second pose", "Use the second pose as the input", () => useReading(result.second_pose)));
    }
  }

  // --- wiring -------------------------------------------------------------------------
  form.addEventListener("input", (event) => {
    if (event.target.id === "in-type") return;
    soon();
  });
  form.addEventListener("change", (event) => {
    if (event.target.id === "in-type") {
      const rotation = state.answer && asRotation(event.target.value, state.answer);
      if (rotation) load(rotation);
      showType();
    }
    if (event.target.id === "in-system" || event.target.id === "out-system") showSystems();
    soon();
  });
  form.addEventListener("submit", (event) => { event.preventDefault(); convert(); });
  for (const button of document.querySelectorAll(".card .copy")) {
    button.addEventListener("click", () => {
      const card = button.closest(".card");
      copy(card.dataset.copy || "", card.querySelector("h3").firstChild.textContent.trim());
    });
  }
  $("copy-curl").addEventListener("click", () => copy($("curl").textContent, "the curl command"));
  $("copy-link").addEventListener("click", () => copy(window.location.href, "the link"));
  $("finder-run").addEventListener("click", find);
  window.addEventListener("hashchange", () => { readHash(); convert(); });

  // For the browser tests and the curious: what the page sent and what it drew.
  window.converterPage = {
    get sent() { return state.sent; },
    get answer() { return state.answer; },
    get busy() { return state.busy; },
    get settled() { return state.settled; },
    get finderSent() { return state.finderSent; },
    get finding() { return state.finding; },
    convert,
  };

  readHash();
  convert();
})();

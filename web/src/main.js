// The page of `csgpt serve`: open a part, pick the surfaces to build on, complete it (or edit it), download it.

import "./main.css";
import { ApiError, Cancelled, cancelJob, request, waitForJob } from "./api.js";
import { Viewer } from "./viewer.js";

const $ = (id) => document.getElementById(id);

const state = {
  part: null, // the open part: {name, script, cells, mesh}
  picked: [], // surface names, in the order they were picked
  result: null, // the last completion's result
  resultJob: null, // its job id (for the downloads)
  busy: false, // a completion is running
  loading: false, // a part is being opened
  completeJob: null, // the id of the completion job running, to cancel it
  openJob: null, // the id of the job opening a part, to cancel it
  edit: null, // the last edit's result
  editing: false, // an edit is running
  editJob: null, // the id of the edit job running, to cancel it
  canEdit: false, // the server has an edit model
};

const CHECK_NAMES = {
  parses: "parses as a script",
  cells_valid: "every new cell is bounded and not empty",
  overlap_free: "no cell overlaps another",
  connected: "every new cell touches the part",
  reuse_used: "uses every picked surface",
};

const viewer = new Viewer($("canvas"), {
  onPick: (name) => togglePick(name),
  onHover: (label, x, y) => showHover(label, x, y),
});

// Errors: shown on the page until dismissed or the next action.

function showError(error) {
  const message = error instanceof ApiError ? error.message : `unexpected error: ${error.message || error}`;
  $("error-text").textContent = message;
  $("error").hidden = false;
  window.csgpt.errors.push(message);
}

function clearError() {
  $("error").hidden = true;
  $("error-text").textContent = "";
}

$("error-close").addEventListener("click", clearError);

// Progress of a job: its stage, its place in the queue, the time it has taken.

const COMPLETE_PROGRESS = { box: "progress", stage: "stage", cancel: "cancel" };
const EDIT_PROGRESS = { box: "edit-progress", stage: "edit-stage", cancel: "edit-cancel" };

function showProgress(ids, job) {
  $(ids.box).hidden = false;
  const fill = $(ids.box).querySelector(".fill");
  const known = typeof job.fraction === "number" && job.status === "running";
  fill.classList.toggle("known", known);
  fill.style.width = known ? `${Math.round(100 * job.fraction)}%` : "";
  // A running completion's (or edit's) stage says what it does and the seconds left;
  // its fraction is the share of its time limit spent.
  const waiting = job.status === "queued" && job.position > 0 ? `${job.position} ahead in the queue; ` : "";
  $(ids.stage).textContent = `${waiting}${job.stage} (${job.seconds.toFixed(0)} s)`;
  $(ids.cancel).disabled = job.stage === "cancelling";
}

// Cancelling: the server drops a queued job at once and stops a running one at its next stage.

async function cancel(id, button) {
  if (!id) return;
  button.disabled = true;
  try {
    await cancelJob(id);
  } catch (error) {
    showError(error);
    button.disabled = false;
  }
}

$("cancel").addEventListener("click", () => cancel(state.completeJob, $("cancel")));
$("cancel-open").addEventListener("click", () => cancel(state.openJob, $("cancel-open")));
$("edit-cancel").addEventListener("click", () => cancel(state.editJob, $("edit-cancel")));

function hideProgress(ids) {
  $(ids.box).hidden = true;
}

// Opening parts.

async function openPart(submit, { fresh = false } = {}) {
  if (state.loading) return;
  clearError();
  state.loading = true;
  updateControls();
  $("part-info").textContent = "opening...";
  try {
    const job = await submit();
    state.openJob = job.id;
    $("cancel-open").hidden = false;
    $("cancel-open").disabled = false;
    const part = await waitForJob(job, (j) => {
      $("part-info").textContent = `${j.stage} (${j.seconds.toFixed(0)} s)`;
    });
    setPart(fresh ? { ...part, picked: [], text: null } : part);
  } catch (error) {
    const before = state.part ? describePart(state.part) : "";
    if (error instanceof Cancelled) {
      $("part-info").textContent = before ? `opening cancelled; ${before}` : "opening cancelled";
      window.csgpt.cancelled += 1;
    } else {
      $("part-info").textContent = before;
      showError(error);
    }
  } finally {
    state.loading = false;
    state.openJob = null;
    $("cancel-open").hidden = true;
    updateControls();
  }
}

function describePart(part) {
  const shown = part.mesh.surfaces.filter((s) => s.shown).length;
  return `${part.name}: ${part.cells} cells, ${shown} surfaces to pick from`;
}

function setPart(part) {
  state.part = part;
  state.result = null;
  state.resultJob = null;
  $("result").hidden = true;
  clearEditResult();
  $("empty").hidden = true;
  viewer.showPart(part.mesh);
  state.picked = [];
  for (const name of part.picked || []) if (!state.picked.includes(name)) state.picked.push(name);
  $("text").value = part.text || "";
  viewer.setPicked(state.picked);
  renderPicked();
  $("part-info").textContent = describePart(part);
  window.csgpt.part = part.name;
  window.csgpt.ready = true;
  updateControls();
}

$("open-example").addEventListener("click", () => {
  const name = $("example").value;
  const keep = $("keep").value ? Number($("keep").value) : null;
  openPart(() => request("/api/parts/example", { json: { name, cells: keep } }));
});

$("example").addEventListener("change", () => syncKeep());

$("upload").addEventListener("change", () => {
  const file = $("upload").files[0];
  if (!file) return;
  const form = new FormData();
  form.append("file", file);
  form.append("name", file.name);
  openPart(() => request("/api/parts/upload", { form }));
  $("upload").value = "";
});

$("use-result").addEventListener("click", () => {
  if (!state.result || !state.result.full_script) return;
  const name = `${state.part.name} + completion`;
  // The completed part's reuse line names the surfaces of the last request: start afresh.
  openPart(() => request("/api/parts/script", { json: { text: state.result.full_script, name } }), { fresh: true });
});

function syncKeep() {
  const option = $("example").selectedOptions[0];
  if (!option) return;
  $("keep").max = option.dataset.cells;
  $("keep").value = option.dataset.cells;
}

// Picking surfaces.

function togglePick(name) {
  if (state.busy) return;
  const at = state.picked.indexOf(name);
  if (at >= 0) state.picked.splice(at, 1);
  else state.picked.push(name);
  viewer.setPicked(state.picked);
  renderPicked();
  updateControls();
}

function renderPicked() {
  const list = $("picked");
  list.replaceChildren();
  if (state.picked.length === 0) {
    const li = document.createElement("li");
    li.className = "none";
    li.textContent = state.part ? "none yet: click a face" : "open a part first";
    list.append(li);
    return;
  }
  for (const name of state.picked) {
    const surface = viewer.surfaces.find((s) => s.name === name);
    const li = document.createElement("li");
    li.dataset.surface = name;
    li.title = surface ? surface.label : name;
    li.textContent = surface ? surface.label : name;
    const drop = document.createElement("button");
    drop.type = "button";
    drop.textContent = "×";
    drop.setAttribute("aria-label", `drop ${name}`);
    drop.addEventListener("click", () => togglePick(name));
    li.append(drop);
    list.append(li);
  }
}

function showHover(label, x, y) {
  const box = $("hover");
  if (!label) {
    box.hidden = true;
    return;
  }
  const view = $("view").getBoundingClientRect();
  box.textContent = label;
  box.style.left = `${x - view.left + 14}px`;
  box.style.top = `${y - view.top + 14}px`;
  box.hidden = false;
}

// Completing.

function numberOf(id) {
  const value = Number($(id).value);
  return Number.isFinite(value) && $(id).value !== "" ? value : null;
}

$("complete").addEventListener("click", async () => {
  if (state.busy || !state.part || state.picked.length === 0) return;
  clearError();
  state.busy = true;
  window.csgpt.result = null;
  updateControls();
  viewer.clearCompletion();
  clearEditResult();
  $("result").hidden = true;
  let cancelled = false;
  $("complete-note").textContent = "";
  try {
    const job = await request("/api/complete", {
      json: {
        script: state.part.script,
        reuse: state.picked,
        text: $("text").value.trim() || null,
        name: state.part.name,
        ...samplingSettings(),
      },
    });
    state.completeJob = job.id;
    $("cancel").disabled = false;
    const result = await waitForJob(job, (j) => showProgress(COMPLETE_PROGRESS, j));
    state.result = result;
    state.resultJob = job.id;
    showResult(result, job.id);
  } catch (error) {
    if (error instanceof Cancelled) {
      cancelled = true;
      window.csgpt.cancelled += 1;
    } else {
      showError(error);
    }
  } finally {
    hideProgress(COMPLETE_PROGRESS);
    state.busy = false;
    state.completeJob = null;
    updateControls();
    if (cancelled) $("complete-note").textContent = "The completion was cancelled.";
  }
});

function showResult(result, jobId) {
  $("result").hidden = false;
  const candidates = result.candidates.length;
  const passing = result.candidates.filter((c) => c.passed).length;
  if (result.passed) {
    const late = result.timed_out ? ` The time limit stopped the search after ${result.seconds} s.` : "";
    const what = result.note ? `: ${result.note}` : "";
    $("summary").textContent =
      `${result.cells.output} new ${result.cells.output === 1 ? "cell" : "cells"} (in colour)${what}; ` +
      `${passing} of ${candidates} candidates passed every check.${late}`;
    viewer.showCompletion(result.mesh);
    viewer.setCompletionVisible($("show-completion").checked);
  } else {
    $("summary").textContent = "No completion passed the checks; try other surfaces, a text, or more candidates.";
    showError(new ApiError(result.why_none));
  }
  const checks = $("checks");
  checks.replaceChildren();
  for (const [name, ok] of Object.entries(result.checks)) {
    const li = document.createElement("li");
    li.className = ok ? "ok" : "failed";
    li.dataset.check = name;
    li.textContent = CHECK_NAMES[name] || name;
    checks.append(li);
  }
  const downloads = $("downloads");
  downloads.replaceChildren();
  showDownloads(downloads, result.downloads, jobId);
  const list = $("candidates");
  list.replaceChildren();
  for (const c of result.candidates) {
    const li = document.createElement("li");
    let verdict = c.passed ? "passed" : c.problems.join("; ");
    if (c.passed && c.overhang > 1e-6) verdict += `, reaches ${c.overhang.toPrecision(3)} mm past the face`;
    if (c.passed && c.trimmed) verdict += `, cut back to the face (it reached ${c.trimmed.toPrecision(3)} mm past)`;
    li.textContent = `log-prob ${c.log_prob.toFixed(1)}, ${c.tokens} tokens: ${verdict}`;
    list.append(li);
  }
  $("completion-script").textContent = result.completion_script || "";
  $("use-result").hidden = !result.passed;
  $("completion-details").hidden = !result.passed;
  $("show-completion").parentElement.hidden = !result.passed;
  window.csgpt.result = {
    passed: result.passed,
    checks: result.checks,
    outputCells: result.cells.output,
    shown: viewer.output.children.length,
  };
}

function showDownloads(element, formats, jobId) {
  element.replaceChildren();
  for (const fmt of formats) {
    const a = document.createElement("a");
    a.href = `/api/jobs/${jobId}/download/${fmt}`;
    a.download = "";
    a.textContent = { script: "script (.py)", step: "STEP", stl: "STL" }[fmt] || fmt;
    element.append(a);
  }
}

$("show-completion").addEventListener("change", () => viewer.setCompletionVisible($("show-completion").checked));

// Editing the whole part by an instruction: the part before and after are shown in turn.

$("edit").addEventListener("click", () => runEdit());
$("instruction").addEventListener("input", () => updateControls());
$("instruction").addEventListener("keydown", (event) => {
  if (event.key === "Enter") runEdit();
});

async function runEdit() {
  const instruction = $("instruction").value.trim();
  if (state.editing || state.busy || state.loading || !state.part || !state.canEdit || !instruction) return;
  clearError();
  state.editing = true;
  window.csgpt.edit = null;
  updateControls();
  viewer.clearCompletion();
  $("result").hidden = true;
  state.result = null;
  clearEditResult();
  let cancelled = false;
  $("edit-note").textContent = "";
  try {
    const job = await request("/api/edit", {
      json: {
        script: state.part.script,
        instruction,
        name: state.part.name,
        ...samplingSettings(),
      },
    });
    state.editJob = job.id;
    $("edit-cancel").disabled = false;
    const result = await waitForJob(job, (j) => showProgress(EDIT_PROGRESS, j));
    showEditResult(result, job.id);
  } catch (error) {
    if (error instanceof Cancelled) {
      cancelled = true;
      window.csgpt.cancelled += 1;
    } else {
      showError(error);
    }
  } finally {
    hideProgress(EDIT_PROGRESS);
    state.editing = false;
    state.editJob = null;
    updateControls();
    if (cancelled) $("edit-note").textContent = "The edit was cancelled.";
  }
}

// The Sampling fields, which completions and edits share.
function samplingSettings() {
  return {
    num_candidates: numberOf("num-candidates"),
    max_new_tokens: numberOf("max-new-tokens"),
    temperature: numberOf("temperature"),
    seed: numberOf("seed"),
    time_limit: numberOf("time-limit"),
  };
}

function cellsWord(n) {
  return n === 1 ? "1 cell" : `${n} cells`;
}

function showEditResult(result, jobId) {
  state.edit = result;
  $("edit-result").hidden = false;
  const passing = result.candidates.filter((c) => c.passed).length;
  const answers = `${passing} of ${result.candidates.length} answers passed every check`;
  const late = result.timed_out ? ` The time limit stopped the search after ${result.seconds} s.` : "";
  if (result.passed) {
    const sizes = `${cellsWord(result.cells.before)} before, ${cellsWord(result.cells.after)} after`;
    if (result.changed && result.changed.length) {
      $("edit-summary").textContent =
        `Changed surfaces ${result.changed.join(" ")}: ${result.removed.join(" ")} moved with them (in colour), ` +
        `the others kept; ${sizes}; ${answers}.${late}`;
    } else {
      const removed = result.removed.length ? `Removed ${result.removed.join(" ")}` : "Removed nothing";
      const added = result.cells.added ? `added ${cellsWord(result.cells.added)} (in colour)` : "added nothing";
      $("edit-summary").textContent = `${removed}, ${added}: ${sizes}; ${answers}.${late}`;
    }
  } else {
    $("edit-summary").textContent = "No edit passed the checks; try other words, more candidates or more time.";
    showError(new ApiError(result.why_none));
  }
  showDownloads($("edit-downloads"), result.downloads, jobId);
  const list = $("edit-candidates");
  list.replaceChildren();
  for (const c of result.candidates) {
    const li = document.createElement("li");
    const verdict = c.passed ? "passed" : c.problems.join("; ");
    li.textContent = `log-prob ${c.log_prob.toFixed(1)}, ${c.removes}: ${verdict}`;
    list.append(li);
  }
  $("edit-script").textContent = result.after_script || "";
  for (const id of ["edit-views", "use-edit", "edit-close", "edit-script-details"]) $(id).hidden = !result.passed;
  window.csgpt.edit = {
    passed: result.passed,
    whyNone: result.why_none,
    removed: result.removed,
    cells: result.cells,
    view: null,
    shown: 0,
  };
  if (result.passed) {
    document.querySelector("input[name=edit-view][value=after]").checked = true;
    showEditView("after", { frame: true });
  }
}

/** Show the edited part before or after the edit in place of the open part; framed on both at first. */
function showEditView(view, { frame = false } = {}) {
  const { before, after } = state.edit.meshes;
  const box = frame
    ? [0, 1].map((k) => [0, 1, 2].map((i) => (k ? Math.max : Math.min)(before.box[k][i], after.box[k][i])))
    : null;
  viewer.showEdit(view === "after" ? after : before, box);
  const added = state.edit.cells.added ? " (added cells in colour)" : "";
  $("view-label").textContent = view === "after" ? `after the edit${added}` : "before the edit";
  $("view-label").hidden = false;
  window.csgpt.edit.view = view;
  window.csgpt.edit.shown = viewer.edited.children.length;
}

for (const radio of document.querySelectorAll("input[name=edit-view]")) {
  radio.addEventListener("change", () => {
    if (radio.checked && state.edit && state.edit.passed) showEditView(radio.value);
  });
}

/** Hide the last edit, and show the open part again. */
function clearEditResult() {
  state.edit = null;
  $("edit-result").hidden = true;
  $("view-label").hidden = true;
  viewer.clearEdit();
  if (window.csgpt && window.csgpt.edit) window.csgpt.edit.view = null;
}

$("edit-close").addEventListener("click", () => clearEditResult());

$("use-edit").addEventListener("click", () => {
  if (!state.edit || !state.edit.after_script) return;
  const name = `${state.part.name} edited`;
  openPart(() => request("/api/parts/script", { json: { text: state.edit.after_script, name } }), { fresh: true });
});

function updateControls() {
  const working = state.busy || state.editing;
  $("complete").disabled = working || state.loading || !state.part || state.picked.length === 0;
  $("complete").textContent = state.busy ? "Completing..." : "Complete";
  const instruction = $("instruction").value.trim();
  $("edit").disabled = working || state.loading || !state.part || !state.canEdit || !instruction;
  $("edit").textContent = state.editing ? "Editing..." : "Edit";
  $("instruction").disabled = !state.canEdit;
  $("open-example").disabled = state.loading || working;
  $("upload").disabled = state.loading || working;
  $("use-result").disabled = state.loading || working;
  $("use-edit").disabled = state.loading || working;
}

// Start: the examples, and what the model accepts.

async function start() {
  renderPicked();
  try {
    const [examples, health, settings] = await Promise.all([
      request("/api/examples"),
      request("/api/health"),
      request("/api/settings"),
    ]);
    applySettings(settings);
    const select = $("example");
    for (const example of examples) {
      const option = document.createElement("option");
      option.value = example.name;
      option.dataset.cells = example.cells;
      option.textContent = `${example.name} (${example.cells} cells)`;
      option.title = example.about;
      select.append(option);
    }
    syncKeep();
    if (health.accepts_text === false) {
      $("text").disabled = true;
      $("text").placeholder = "this model was trained without texts";
    }
    state.canEdit = health.can_edit === true;
    if (!state.canEdit) $("instruction").placeholder = "no edit model: start csgpt serve with --edit-model DIR";
    if (settings.limits.instruction) $("instruction").maxLength = settings.limits.instruction;
    updateControls();
  } catch (error) {
    showError(error);
  }
}

// The sampling fields start from the server's decoding settings, with their help and limits.
function applySettings(settings) {
  for (const input of document.querySelectorAll("[data-setting]")) {
    const about = settings.decoding[input.dataset.setting];
    if (!about) continue;
    input.value = about.default;
    input.title = about.help;
    const most = settings.limits[input.dataset.setting];
    if (most !== undefined) input.max = most;
  }
  window.csgpt.settings = settings;
}

// A small hook for tests: where a surface shows on the screen, and what the page holds.
window.csgpt = {
  ready: false,
  part: null,
  result: null,
  edit: null, // the last edit: passed, why none passed, removed, cells, and the view shown (before, after)
  errors: [],
  cancelled: 0, // jobs cancelled from the page
  settings: null, // the decoding settings the server sent
  picked: () => [...state.picked],
  surfaceScreenPoint: (name) => viewer.screenPoint(name),
  visibleSurfaces: () => viewer.surfaces.map((s) => s.name).filter((n) => viewer.screenPoint(n) !== null),
};

start();

// One study, live: header and progress, the convergence (Fig. 8), variables (Fig. 7) and
// profile (Fig. 9) figures, the generations, the latest generation's candidates, the best
// design, and one evaluation in detail. Updates arrive as server-sent events (fetch stream,
// with the API key); if the stream cannot be held the page polls for what is new.
import { getJSON, sendJSON, streamEvents, loadImage, download, getBlob } from "./api.js";
import { el, clear, fill, fmt, time, showError } from "./dom.js";
import { DataTable } from "./table.js";

const TERMINAL = ["completed", "failed", "cancelled"];
const POLL_MS = 2000;
const PLOTS = [
  ["convergence", "Best and mean objective per generation (Fig. 8)"],
  ["variables", "Design variables of the best design per generation (Fig. 7)"],
  ["profile", "Best hull over the parent A1, to scale (Fig. 9)"],
];

function hullButtons(base, label) {
  return el("span", { class: "exports" }, el("span", { class: "hint" }, label),
    ...[["csv", "offsets CSV"], ["stl", "STL"], ["step", "STEP"]].map(([f, text]) =>
      el("button", { type: "button", class: "quiet", onclick: () => download(`${base}/hull.${f}`, `${label.replace(/\W+/g, "-")}.${f}`) }, text)));
}

export function studyView(root, id, query) {
  const base = `/studies/${id}`;
  const abort = new AbortController();
  let stopped = false;
  let study = null;
  let lastGen = -1;
  let variables = [];
  let pollTimer = null;
  let refreshTimer = null;
  let failures = 0;
  let shownGeneration = null;

  const title = el("h1", { id: "study-title" }, id);
  const status = el("span", { id: "study-status", class: "status" });
  const genCount = el("span", { id: "gen-count" });
  const bar = el("progress", { id: "study-progress", max: 100, value: 0 });
  const best = el("span", { id: "best-so-far" });
  const live = el("span", { id: "live", class: "hint" });
  const current = el("span", { id: "current", class: "hint" });
  const errorBox = el("div", { class: "error", id: "study-error" });
  const cancel = el("button", { type: "button", id: "cancel", onclick: () => act("cancel") }, "Cancel");
  const resume = el("button", { type: "button", id: "resume", onclick: () => act("resume") }, "Resume");
  const report = el("span", { class: "exports" },
    el("button", { type: "button", class: "quiet", id: "open-report", onclick: openReport }, "Open report"),
    el("button", { type: "button", class: "quiet", onclick: () => download(`${base}/report.html?download=true`, `study-${id}-report.html`) }, "Save report (HTML)"));

  const images = {};
  const plotBlocks = PLOTS.map(([name, caption]) => {
    const img = el("img", { id: `plot-${name}`, alt: caption, dataset: { version: "-1" } });
    images[name] = img;
    return el("figure", { class: "plot" }, img,
      el("figcaption", {}, caption, " ", el("span", { class: "exports" },
        ...["png", "svg"].map((f) => el("button", { type: "button", class: "quiet",
          onclick: () => download(`${base}/plots/${name}.${f}?download=true`, `study-${id}-${name}.${f}`) }, f.toUpperCase())))));
  });

  const generations = new DataTable({ id: "generations-table", exportPath: `${base}/tables/generations`, filename: `study-${id}-generations` });
  const candidates = new DataTable({
    id: "candidates-table", filename: `study-${id}-candidates`,
    exportPath: (kind) => `${base}/tables/candidates.${kind}` + (shownGeneration === null ? "" : `?generation=${shownGeneration}`),
    onRowClick: (row) => showCandidate(row),
  });
  const bestTable = new DataTable({ id: "best-table", exportPath: `${base}/tables/best`, filename: `study-${id}-best` });
  const detail = el("section", { id: "evaluation-detail" },
    el("p", { class: "hint" }, "Click a candidate to see its evaluation."));

  root.append(
    el("div", { class: "title-row" }, title, status, live),
    el("p", { class: "facts" }, el("strong", {}, "generation "), genCount, " ", bar, " ", current),
    el("p", { class: "facts" }, el("strong", {}, "best so far: "), best),
    el("p", { id: "settings", class: "hint" }),
    el("div", { class: "actions" }, cancel, resume, report),
    errorBox,
    el("div", { class: "plots" }, plotBlocks),
    el("div", { class: "exports-row" }, hullButtons(`${base}/best`, "best design"), hullButtons("/designs/A1", "parent A1")),
    bestTable.node, generations.node, candidates.node, detail);

  function unit() {
    if (!study) return "";
    if ((study.settings.speeds || []).length > 1) return "(scaled, -)";
    return { P1: "N", P2: "-", P3: "W" }[study.problem] || "";
  }

  function showStudy(s) {
    study = s;
    title.textContent = s.name || `Study ${s.id}`;
    status.textContent = s.status + (s.cancel_requested && s.status === "running" ? " (cancelling)" : "");
    status.className = `status ${s.status}`;
    const p = s.progress;
    genCount.textContent = `${p.generations_done} of ${p.generations_total}`;
    genCount.dataset.done = String(p.generations_done);
    bar.value = p.percent;
    current.textContent = p.current ? `generation ${p.current.index}: ${p.current.settled} of ${p.current.evaluations} evaluations done` : "";
    best.textContent = s.best && s.best.fitness !== null ? `${fmt(s.best.fitness)} ${unit()}` : "none yet";
    const search = s.strategy === "surrogate"
      ? `surrogate search over ${[...(s.settings.cheap_fidelities || []), s.settings.fidelity].join(" < ")}, ` +
        `${s.search.evaluations_spent} of ${s.search.budget} evaluations spent, batches of ${s.settings.batch_size}` +
        (s.search.model_error === null ? "" : `, model error ${fmt(100 * s.search.model_error)} %`)
      : `GA, population ${s.settings.population}`;
    document.getElementById("settings").textContent =
      `${s.problem} at U = ${(s.settings.speeds || []).join(", ")} m/s, ${s.settings.fidelity}, ` +
      `${search}, seed ${s.settings.seed}; started ${time(s.started_at) || "not yet"}` +
      (s.finished_at ? `, ended ${time(s.finished_at)}` : "") +
      (s.search.stop_reason ? ` (${s.search.stop_reason})` : "");
    errorBox.textContent = s.error || "";
    cancel.hidden = TERMINAL.includes(s.status);
    resume.hidden = !(s.status === "cancelled" || s.status === "failed");
    if (TERMINAL.includes(s.status)) live.textContent = `finished (${s.status})`;
  }

  function rowOf(g) {
    const row = { generation: g.index, best_fitness: g.best_fitness, mean_fitness: g.mean_fitness, evaluations: g.evaluations };
    if (study && study.strategy === "surrogate") row.model_error = g.model_error === null || g.model_error === undefined ? null : 100 * g.model_error;
    for (const v of variables) {
      if (v === "duct_angle") row[v] = g.best_vector && g.best_vector.length > 5 ? g.best_vector[5] : null;
      else row[v] = g.best_parameters ? g.best_parameters[v] : null;
    }
    return row;
  }

  function addGenerations(items) {
    const fresh = items.filter((g) => g.index > lastGen);
    if (!fresh.length) return;
    lastGen = fresh[fresh.length - 1].index;
    generations.append(fresh.map(rowOf));
    scheduleRefresh();
  }

  function scheduleRefresh() {
    clearTimeout(refreshTimer);
    refreshTimer = setTimeout(refresh, 250);
  }

  async function refresh() {
    if (stopped) return;
    const version = study ? study.progress.generations_done : 0;
    const jobs = PLOTS.map(([name]) => loadImage(images[name], `${base}/plots/${name}.svg`)
      .then(() => { images[name].dataset.version = String(version); }));
    jobs.push(loadCandidates(lastGen >= 0 ? lastGen : null));
    jobs.push(getJSON(`${base}/tables/best.json`).then((t) => bestTable.set(t)));
    const results = await Promise.allSettled(jobs);
    const failed = results.find((r) => r.status === "rejected");
    if (failed && !stopped) errorBox.textContent = failed.reason.message;
  }

  async function loadCandidates(generation) {
    if (generation === null) { candidates.set({ title: "Candidates (none committed yet)", columns: [], rows: [] }); return; }
    shownGeneration = generation;
    const t = await getJSON(`${base}/tables/candidates.json?generation=${generation}`);
    candidates.set(t);
  }

  async function showCandidate(row) {
    const ids = String(row.evaluations || "").split(" ").filter(Boolean);
    fill(detail, el("h3", {}, `Candidate ${row.id} (generation ${row.generation}, position ${row.position})`),
      row.reason ? el("p", { class: "error" }, row.reason) : null,
      row.status === "infeasible" ? null : hullButtons(`${base}/candidates/${row.id}`, `candidate ${row.id}`));
    if (!ids.length) return;
    const pick = el("select", { id: "evaluation-pick", onchange: () => showEvaluation(pick.value, holder) },
      ids.map((e) => el("option", { value: e }, `evaluation ${e}`)));
    const holder = el("div", { id: "evaluation-body" });
    if (ids.length > 1) detail.append(el("p", {}, "operating point: ", pick));
    detail.append(holder);
    showEvaluation(ids[0], holder);
  }

  async function showEvaluation(eid, holder) {
    fill(holder, el("p", { class: "hint" }, "loading…"));
    try {
      const e = await getJSON(`${base}/evaluations/${eid}`);
      const table = new DataTable({ id: "result-table", exportPath: `${base}/evaluations/${eid}/result`, filename: `evaluation-${eid}-result` });
      table.set({ title: `Evaluation ${eid}: U = ${fmt(e.speed)} m/s, ${e.fidelity}, ${e.status}`,
        columns: [{ key: "quantity", unit: "" }, { key: "unit", unit: "" }, { key: "value", unit: "" }, { key: "note", unit: "" }],
        rows: e.quantities });
      fill(holder, table.node);
      if (e.reason) holder.append(el("p", { class: "error" }, e.reason));
      const r = e.result || {};
      if (r.separated === true || r.separated === false) {
        holder.append(el("p", { id: "separation", class: r.separated ? "error" : "hint" }, r.separated
          ? `Flow separated: reversed wall shear over ${(100 * r.separation_extent).toFixed(1)} % of the hull length (the stern); drag and lift of a separated stern are uncertain at this fidelity.`
          : "Flow attached: no reversed wall shear on the hull."));
      }
      if (e.links.pressure_svg) {
        const img = el("img", { id: "plot-pressure", alt: "pressure coefficient along the hull" });
        holder.append(el("figure", { class: "plot" }, img, el("figcaption", {}, "C_p along the hull (Fig. 10) ",
          el("span", { class: "exports" }, ...[["png", "PNG"], ["svg", "SVG"]].map(([f, t]) =>
            el("button", { type: "button", class: "quiet", onclick: () => download(`${base}/evaluations/${eid}/plots/pressure.${f}?download=true`, `evaluation-${eid}-pressure.${f}`) }, t)),
          ...[["csv", "CSV"], ["json", "JSON"]].map(([f, t]) =>
            el("button", { type: "button", class: "quiet", onclick: () => download(`${base}/evaluations/${eid}/pressure.${f}`, `evaluation-${eid}-pressure.${f}`) }, t))))));
        loadImage(img, e.links.pressure_svg).catch((err) => holder.append(el("p", { class: "error" }, err.message)));
      } else {
        holder.append(el("p", { class: "hint", id: "no-pressure" },
          `C_p along the hull and y+: not computed by the ${e.fidelity} fidelity (RANS presets report them).`));
      }
      if (e.links.case) {
        holder.append(el("p", {}, el("button", { type: "button", id: "case-download",
          onclick: () => download(e.links.case, `evaluation-${eid}-case.tar.gz`) }, "OpenFOAM case (.tar.gz)"),
          el("span", { class: "hint" }, " unpack, then open case.foam in ParaView")));
      }
    } catch (error) {
      clear(holder);
      showError(holder, error);
    }
  }

  async function act(what) {
    try {
      showStudy(await sendJSON("POST", `${base}/${what}`));
      if (what === "resume") connect();
    } catch (error) {
      errorBox.textContent = error.message;
    }
  }

  async function openReport() {
    try {
      const blob = await getBlob(`${base}/report.html`);
      window.open(URL.createObjectURL(blob), "_blank", "noopener");
    } catch (error) {
      errorBox.textContent = error.message;
    }
  }

  // -- live updates: the stream first, polling if it cannot be held ---------------------------
  async function connect() {
    if (stopped || (study && TERMINAL.includes(study.status))) return;
    if (query.get("transport") === "poll" || failures >= 3) return poll();
    live.textContent = "live (stream)";
    try {
      await streamEvents(`${base}/events?after=${lastGen}`, (name, data) => {
        failures = 0;
        if (name === "generation") addGenerations([data]);
        else if (name === "study") showStudy(data);
        else if (name === "end") { live.textContent = `finished (${data.status})`; scheduleRefresh(); }
      }, abort.signal);
    } catch (error) {
      if (stopped) return;
      failures += 1;
    }
    if (stopped || (study && TERMINAL.includes(study.status))) return;
    // The server closes long streams now and then; reconnect after what we have.
    setTimeout(connect, failures ? 1000 * failures : 100);
  }

  async function poll() {
    if (stopped) return;
    live.textContent = "live (polling)";
    try {
      const [s, page] = await Promise.all([getJSON(base), getJSON(`${base}/generations?after=${lastGen}`)]);
      addGenerations(page.items);
      showStudy(s);
      if (TERMINAL.includes(s.status) && page.next_after === null) { scheduleRefresh(); return; }
    } catch (error) {
      errorBox.textContent = error.message;
    }
    pollTimer = setTimeout(poll, POLL_MS);
  }

  (async () => {
    try {
      const [s, problems, gens] = await Promise.all([
        getJSON(base), getJSON("/problems"), getJSON(`${base}/tables/generations.json`)]);
      showStudy(s);
      variables = problems.find((p) => p.name === s.problem).variables.map((v) => v.name);
      generations.set(gens);
      lastGen = gens.rows.length ? gens.rows[gens.rows.length - 1].generation : -1;
      await refresh();
      connect();
    } catch (error) {
      clear(root);
      showError(root, error);
    }
  })();

  return {
    stop() {
      stopped = true;
      abort.abort();
      clearTimeout(pollTimer);
      clearTimeout(refreshTimer);
    },
  };
}

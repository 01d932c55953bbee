// errandbot chat page: type an errand, approve or correct its plan, follow the robot, choose.
//
// The server's database is the state: on every live event for the run on screen the page reads
// GET /api/runs/{id} again and redraws the parts that changed, so a reload, a second tab or a
// dropped WebSocket all show the same thing. Everything read by the camera or written by a model
// is shown with textContent, never as HTML. The token is kept in localStorage and sent only in
// the Authorization header and as the WebSocket's first message, never in a URL.
"use strict";

(function () {
  const $ = (sel) => document.querySelector(sel);
  // Run statuses by name (S.WAITING is "waiting"), and which of them are finished or still
  // going: read from GET /api/meta, so the page and the server name them once.
  let S = {};
  let FINISHED = new Set();
  let OPEN = new Set();
  const state = {
    token: localStorage.getItem("errandbot.token") || "",
    user: null,
    places: {},
    runs: [],
    current: null,
    view: null,
    ws: null,
    retry: 0,
    refreshTimer: null,
    listTimer: null,
    sections: {},
    spatial: null,
    images: {},
  };

  function el(tag, attrs, ...children) {
    const node = document.createElement(tag);
    for (const [key, value] of Object.entries(attrs || {})) {
      if (value === undefined || value === null || value === false) continue;
      if (key === "class") node.className = value;
      else if (key === "text") node.textContent = value;
      else if (key.startsWith("on")) node.addEventListener(key.slice(2), value);
      else if (key === "dataset") Object.assign(node.dataset, value);
      else node.setAttribute(key, value === true ? "" : value);
    }
    for (const child of children.flat()) {
      if (child === null || child === undefined || child === false) continue;
      node.append(child instanceof Node ? child : document.createTextNode(String(child)));
    }
    return node;
  }

  function showError(message) {
    const box = $("#error");
    box.textContent = message || "";
    box.hidden = !message;
  }

  async function api(method, path, body) {
    const response = await fetch(path, {
      method,
      headers: Object.assign({ Authorization: "Bearer " + state.token },
        body !== undefined ? { "Content-Type": "application/json" } : {}),
      body: body !== undefined ? JSON.stringify(body) : undefined,
      cache: "no-store",
    });
    if (response.status === 401) {
      signOut("Your token was not accepted; sign in again.");
      throw new Error("not signed in");
    }
    const data = (response.headers.get("content-type") || "").includes("json") ? await response.json() : null;
    if (!response.ok) throw new Error((data && data.detail && (typeof data.detail === "string" ? data.detail : JSON.stringify(data.detail))) || response.statusText);
    return data;
  }

  // ------------------------------------------------------------------ sign in

  function signOut(message) {
    localStorage.removeItem("errandbot.token");
    state.token = "";
    state.user = null;
    if (state.ws) { state.ws.onclose = null; state.ws.close(); state.ws = null; }
    $("#main").hidden = true;
    $("#login").hidden = false;
    $("#who").textContent = "";
    $("#login-error").textContent = message || "";
  }

  async function signIn(token) {
    state.token = token.trim();
    try {
      const me = await api("GET", "/api/me");
      state.user = me.name;
    } catch (err) {
      if (state.token) $("#login-error").textContent = err.message === "not signed in" ? "That token was not accepted." : err.message;
      return;
    }
    localStorage.setItem("errandbot.token", state.token);
    $("#login").hidden = true;
    $("#main").hidden = false;
    $("#who").textContent = state.user;
    const meta = await api("GET", "/api/meta");
    state.variable = new RegExp(meta.variable_pattern, "g");
    S = meta.statuses;
    FINISHED = new Set(meta.finished);
    OPEN = new Set(meta.open);
    const world = await api("GET", "/api/world");
    for (const place of world.places) state.places[place.symbol] = place;
    connect();
    await loadRuns();
    loadApprovals();
    const wanted = new URLSearchParams(location.hash.slice(1)).get("run");
    if (wanted && state.runs.some((r) => r.run_id === wanted)) select(wanted);
    else if (state.runs.length) select(state.runs[0].run_id);
    else newErrand();
  }

  // ------------------------------------------------------------------ live events

  function connect() {
    const ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws");
    state.ws = ws;
    ws.onopen = () => ws.send(JSON.stringify({ token: state.token }));
    ws.onmessage = (msg) => {
      const data = JSON.parse(msg.data);
      if (data.type === "hello") {
        state.retry = 0;
        setLive(true);
        if (state.current) refresh(state.current);
        loadRunsSoon();
        return;
      }
      if (data.type === "error") { setLive(false); return; }
      if (data.run_id) {
        if (data.run_id === state.current) refreshSoon(data.run_id);
        if (data.type === "run" && data.corrected_by && data.run_id === state.current) select(data.corrected_by);
        loadRunsSoon();
      }
    };
    ws.onclose = () => {
      setLive(false);
      if (!state.token) return;
      state.retry = Math.min(state.retry + 1, 6);
      setTimeout(() => { if (state.token) connect(); }, 250 * 2 ** state.retry);
    };
  }

  function setLive(on) {
    const dot = $("#conn");
    dot.classList.toggle("live", on);
    dot.title = on ? "live" : "reconnecting…";
  }

  function refreshSoon(runId) {
    clearTimeout(state.refreshTimer);
    state.refreshTimer = setTimeout(() => refresh(runId), 30);
  }

  function loadRunsSoon() {
    clearTimeout(state.listTimer);
    state.listTimer = setTimeout(loadRuns, 150);
  }

  // ------------------------------------------------------------------ history

  async function loadRuns() {
    try {
      state.runs = await api("GET", "/api/runs");
    } catch (err) { return; }
    const list = $("#run-list");
    list.replaceChildren(...state.runs.map((run) => el("li", { class: run.run_id === state.current ? "selected" : "" },
      el("button", { class: "run-link", type: "button", dataset: { run: run.run_id }, onclick: () => { select(run.run_id); closeHistory(); } },
        el("span", { class: "run-text", text: run.instruction }),
        el("span", { class: "badge " + run.status, text: label(run.status) })))));
  }

  async function loadApprovals() {
    let found;
    try { found = await api("GET", "/api/approvals"); } catch (err) { return; }
    $("#approval-list").replaceChildren(...found.map((a) => el("li", {},
      el("span", { class: "run-text", text: (a.instruction || "task " + a.task_id) + (a.max_price !== null ? " (up to " + a.max_price + ")" : "") }),
      el("button", { class: "link", type: "button", text: "Revoke", onclick: async () => {
        try { await api("POST", "/api/approvals/" + a.id + "/revoke"); } catch (err) { showError(err.message); }
        loadApprovals();
      } }))));
  }

  function label(status) {
    return { [S.WAITING_EXPIRED]: "expired", [S.WAITING]: "waiting for you", [S.SUCCEEDED]: "done" }[status] || status;
  }

  function toggleHistory() { document.body.classList.toggle("history-open"); }
  function closeHistory() { document.body.classList.remove("history-open"); }

  // ------------------------------------------------------------------ one run

  function select(runId) {
    if (state.current !== runId) {
      state.current = runId;
      state.sections = {};
      state.view = null;
      if (state.spatial) { state.spatial.destroy(); state.spatial = null; }
      $("#messages").replaceChildren();
      history.replaceState(null, "", "#run=" + runId);
    }
    for (const li of document.querySelectorAll("#run-list li"))
      li.classList.toggle("selected", li.querySelector(".run-link").dataset.run === runId);
    refresh(runId);
  }

  function newErrand() {
    state.current = null;
    state.sections = {};
    state.view = null;
    if (state.spatial) { state.spatial.destroy(); state.spatial = null; }
    history.replaceState(null, "", "#");
    $("#messages").replaceChildren(el("div", { class: "bubble robot intro" },
      el("p", { text: "Tell me an errand. Leave what you cannot know yet between @ signs:" }),
      el("p", { class: "example", text: "Go to the Subway and buy @food@." }),
      el("p", { class: "example", text: "Go to the fridge and give me @drink@." })));
    $("#instruction").focus();
  }

  async function refresh(runId) {
    let view;
    try {
      view = await api("GET", "/api/runs/" + encodeURIComponent(runId));
    } catch (err) {
      if (err.message !== "not signed in") showError(err.message);
      return;
    }
    if (runId !== state.current) return;
    state.view = view;
    render(view);
  }

  // Each section is redrawn only when its data changed, so a half-done placement or a typed
  // correction survives the events of other parts of the run.
  function section(key, signature, build) {
    const box = $("#messages");
    let entry = state.sections[key];
    if (entry && entry.signature === signature) return entry.node;
    const node = build();
    if (node) node.dataset.section = key;
    if (entry && entry.node && entry.node.parentNode) {
      if (node) entry.node.replaceWith(node); else entry.node.remove();
    } else if (node) {
      const order = ["instruction", "correction", "status", "plan", "progress", "question", "result", "actions"];
      const mine = order.indexOf(key);
      const after = [...box.children].find((child) => order.indexOf(child.dataset.section) > mine);
      box.insertBefore(node, after || null);
    }
    state.sections[key] = { signature, node };
    return node;
  }

  function render(view) {
    showError("");
    section("instruction", view.instruction, () => el("div", { class: "bubble me" }, el("p", { text: view.instruction })));
    section("correction", view.correction || "", () => view.correction
      ? el("div", { class: "bubble me correction" }, el("p", { class: "meta", text: "Correction" }), el("p", { text: view.correction }))
      : null);
    const statusKey = JSON.stringify([view.status, view.error, view.corrected_by]);
    section("status", statusKey, () => statusBubble(view));
    const planKey = JSON.stringify([view.plan, view.script, notDone(view), view.status === S.PLANNING, view.question && view.question.kind === "approve" ? view.question.options_hash : null, view.recall]);
    section("plan", planKey, () => planCard(view));
    const progressKey = JSON.stringify([view.steps, view.where, view.status]);
    section("progress", progressKey, () => progressCard(view));
    const q = view.question && view.question.kind === "choose" ? view.question : null;
    section("question", q ? q.id + q.options_hash + q.present + view.status : "", () => (q ? questionCard(view, q) : null));
    section("result", JSON.stringify([view.status, view.bindings, view.placements]), () => resultCard(view));
    section("actions", JSON.stringify([view.status, view.corrected_by]), () => actionsBar(view));
    const box = $("#messages");
    box.scrollTop = box.scrollHeight;
  }

  function statusBubble(view) {
    if (view.status === S.PLANNING)
      return el("div", { class: "bubble robot thinking", role: "status" }, el("span", { class: "spinner" }), " Planning the errand…");
    if (view.status === S.REFUSED)
      return el("div", { class: "bubble robot error" }, el("p", { text: "I cannot do that errand: " + (view.error || "refused") }));
    if (view.corrected_by)
      return el("div", { class: "bubble robot meta" }, el("p", { text: "This plan was corrected; " }),
        el("button", { class: "link", type: "button", onclick: () => select(view.corrected_by), text: "see the corrected errand" }));
    return null;
  }

  function placeName(symbol) {
    const place = state.places[symbol];
    return place ? place.name : symbol;
  }

  // A plan step with its variables as bound so far ("Go to the @user@" -> "Go to the user's desk").
  function bound(text, bindings) {
    if (!state.variable) return text || "";
    return (text || "").replace(state.variable, (all) => {
      const value = (bindings || {})[all.slice(1, -1)];
      if (value === undefined) return all;
      return String(value).startsWith("/") ? placeName(value).replace(/^the /i, "") : value;
    });
  }

  function describeCall(call) {
    const args = Object.entries(call.args || {}).map(([k, v]) => (String(v).startsWith("/") ? placeName(v) : v));
    return args.length ? `${call.skill}(${args.join(", ")})` : `${call.skill}()`;
  }

  // What the plan does not do of the errand ({text, reason} each): the plan question carries it
  // while the plan waits for approval, the run's report always.
  function notDone(view) {
    const q = view.question && view.question.kind === "approve" ? view.question : null;
    return (q && q.not_done) || view.not_done || [];
  }

  function planCard(view) {
    if (!view.plan || !view.plan.length) return null;
    const approving = view.question && view.question.kind === "approve" && view.status !== S.CANCELLED;
    const undone = notDone(view);
    const card = el("div", { class: "card plan" + (approving ? " pending" : "") },
      el("h3", { text: view.reused ? "Plan (recalled from an earlier errand)" : "Plan" }),
      el("ol", { class: "steps" }, view.plan.map((step, i) => el("li", {},
        el("span", { class: "step-text", text: step }),
        view.script[i] ? el("code", { class: "call", text: describeCall(view.script[i]) }) : null))),
      // The person's words, shown as text (textContent), never as HTML.
      undone.length ? el("ul", { class: "not-done" }, undone.map((n) => el("li", {
        text: `Not done: '${n.text}'` + (n.reason ? ` — ${n.reason}` : "") }))) : null);
    if (approving) {
      const q = view.question;
      const correction = el("div", { class: "correct-box", hidden: true },
        el("label", { for: "correction-text", text: "What should change?" }),
        el("textarea", { id: "correction-text", rows: 2, placeholder: "e.g. bring it to Inaba's desk instead" }),
        el("button", { class: "primary", type: "button", text: "Re-plan", onclick: async (e) => {
          const text = $("#correction-text").value.trim();
          if (!text) { showError("Say what should change."); return; }
          e.target.disabled = true;
          try {
            const started = await api("POST", `/api/runs/${view.run_id}/correct`, { text, options_hash: q.options_hash });
            await loadRuns();
            select(started.run_id);
          } catch (err) { showError(err.message); e.target.disabled = false; }
        } }));
      card.append(el("div", { class: "buttons" },
        el("button", { class: "primary", type: "button", text: "Approve", onclick: (e) => decide(e, view, q, "approve") }),
        el("button", { type: "button", text: "Correct", onclick: () => { correction.hidden = false; $("#correction-text").focus(); } }),
        el("button", { class: "danger", type: "button", text: "Reject", onclick: (e) => decide(e, view, q, "reject") })), correction);
    } else if (view.status !== S.PLANNING && view.status !== S.REFUSED) {
      const approved = !(view.status === S.CANCELLED && !view.trace.some((t) => t.status === "done"));
      card.append(el("p", { class: "meta", text: approved ? "Approved." : "Not run." }));
    }
    return card;
  }

  async function decide(event, view, q, answer) {
    for (const b of event.target.parentNode.querySelectorAll("button")) b.disabled = true;
    try {
      await api("POST", `/api/runs/${view.run_id}/answer`, { variable: null, answer, options_hash: q.options_hash });
    } catch (err) {
      showError(err.message);
      for (const b of event.target.parentNode.querySelectorAll("button")) b.disabled = false;
    }
    refresh(view.run_id);
  }

  function legText(leg) {
    if (leg.kind === "elevator") return `ride the elevator ${leg.floor} → ${leg.to_floor}`;
    return `walk on ${leg.floor}: ${placeName(leg.start)} → ${placeName(leg.end)}`;
  }

  function stepDetail(step) {
    const d = step.detail || {};
    if (step.status === "failed") return d.error || "failed";
    if (step.skill === "go_to" && d.route) return d.route.map(legText).join("; ");
    if (step.skill === "go_to" && step.status === "current") return "on the way to " + placeName(step.args.place);
    if (d.item && d.price) return `${d.item} (${d.price})`;
    if (d.item && d.to) return `${d.item} to ${d.to}`;
    if (d.item) return d.item;
    if (d.said) return `“${d.said}”`;
    return "";
  }

  function progressCard(view) {
    if (!view.steps || !view.steps.length || view.status === S.PLANNING) return null;
    if (!view.trace.length && !view.steps.some((s) => s.status === "current")) return null;
    if (view.question && view.question.kind === "approve") return null;
    const icon = { done: "✓", current: "▶", pending: "·", failed: "✗", skipped: "–" };
    const card = el("div", { class: "card progress" }, el("h3", { text: "Progress" }));
    if (view.where) card.append(el("p", { class: "where" }, "The robot is at ", el("strong", { text: view.where.name }), ` (${view.where.floor}).`));
    card.append(el("ol", { class: "progress-steps" }, view.steps.map((step) => el("li", { class: "step " + step.status, dataset: { status: step.status } },
      el("span", { class: "icon", "aria-hidden": "true", text: icon[step.status] || "·" }),
      el("span", { class: "step-text", text: bound(step.text, view.bindings) || describeCall(step) }),
      stepDetail(step) ? el("span", { class: "detail", text: stepDetail(step) }) : null))));
    return card;
  }

  async function imageUrl(url) {
    if (state.images[url]) return state.images[url];
    const response = await fetch(url, { headers: { Authorization: "Bearer " + state.token } });
    if (!response.ok) throw new Error("image: " + response.statusText);
    state.images[url] = URL.createObjectURL(await response.blob());
    return state.images[url];
  }

  function questionCard(view, q) {
    const offered = q.offered || q.options;
    const choosable = new Set(q.options.map((o) => o.item));
    const card = el("div", { class: "card question", dataset: { variable: q.variable } },
      el("h3", { text: q.prompt }));
    if (view.status === S.WAITING_EXPIRED)
      card.append(el("p", { class: "meta", text: "This question expired; answering it is refused until the run is resumed." }));
    if (q.image_url) {
      const shot = el("figure", { class: "shot" });
      const img = el("img", { alt: "what the robot's camera saw" });
      shot.append(img);
      imageUrl(q.image_url).then((src) => {
        img.onload = () => {
          const svg = document.createElementNS("http://www.w3.org/2000/svg", "svg");
          svg.setAttribute("viewBox", `0 0 ${img.naturalWidth} ${img.naturalHeight}`);
          svg.setAttribute("class", "outlines");
          offered.forEach((o, i) => {
            if (!o.box) return;
            const [x0, y0, x1, y1] = o.box;
            const ok = o.verified !== false;
            const g = document.createElementNS("http://www.w3.org/2000/svg", "g");
            g.setAttribute("class", ok ? "ok" : "bad");
            const rect = document.createElementNS("http://www.w3.org/2000/svg", "rect");
            for (const [k, v] of Object.entries({ x: x0 - 4, y: y0 - 4, width: x1 - x0 + 8, height: y1 - y0 + 8, rx: 6 })) rect.setAttribute(k, v);
            const text = document.createElementNS("http://www.w3.org/2000/svg", "text");
            text.setAttribute("x", x0 - 2);
            text.setAttribute("y", y0 - 10);
            text.textContent = ok ? String(i + 1) : `${i + 1} ?`;
            g.append(rect, text);
            if (ok && choosable.has(o.item) && q.present !== "placement") g.addEventListener("click", () => choose(view, q, o.item, null));
            svg.append(g);
          });
          shot.append(svg);
        };
        img.src = src;
      }).catch((err) => shot.append(el("figcaption", { text: err.message })));
      card.append(shot);
    }
    if (q.present === "placement" && q.destination) {
      const root = el("div", { class: "spatial-root" });
      card.append(root);
      requestAnimationFrame(() => {
        if (state.spatial) state.spatial.destroy();
        state.spatial = new window.SpatialView(root, q.destination,
          offered.map((o) => Object.assign({}, o, { verified: choosable.has(o.item) })),
          ({ item, pose }) => choose(view, q, item, pose));
      });
      return card;
    }
    if (q.placement_unavailable) card.append(el("p", { class: "meta", text: q.placement_unavailable }));
    if (q.typed) {
      // The robot found nothing it could offer: type what you want, or pick a control.
      const input = el("input", { type: "text", class: "typed", "aria-label": "type your choice", placeholder: "type what you want" });
      card.append(el("form", { class: "typed-form", onsubmit: (e) => {
        e.preventDefault();
        if (input.value.trim()) choose(view, q, input.value.trim(), null);
      } }, input, el("button", { class: "primary", type: "submit", text: "Send" })));
    }
    card.append(el("div", { class: "options" }, offered.map((o, i) => {
      const ok = choosable.has(o.item);
      return el("button", { class: "option" + (ok ? "" : " unverified"), type: "button", disabled: !ok, dataset: { item: o.item },
        onclick: () => choose(view, q, o.item, null) },
      el("span", { class: "num", text: String(i + 1) }),
      el("span", { class: "name", text: o.item }),
      o.price ? el("span", { class: "price", text: o.price }) : null,
      o.description ? el("span", { class: "desc", text: o.description }) : null,
      q.options.some((u) => u.usual && u.item === o.item) ? el("span", { class: "usual", text: "your usual" }) : null,
      ok ? null : el("span", { class: "warn", text: "unverified" + (o.reason ? ": " + o.reason : "") }));
    })));
    return card;
  }

  async function choose(view, q, item, pose) {
    for (const b of document.querySelectorAll(".question button")) b.disabled = true;
    try {
      await api("POST", `/api/runs/${view.run_id}/answer`, { variable: q.variable, answer: item, options_hash: q.options_hash, pose });
    } catch (err) {
      showError(err.message);
      delete state.sections.question;
    }
    refresh(view.run_id);
  }

  function resultCard(view) {
    if (!FINISHED.has(view.status) || view.corrected_by) return null;
    const card = el("div", { class: "bubble robot result " + view.status });
    const chosen = Object.entries(view.bindings || {}).filter(([k]) => k !== "user").map(([k, v]) => `@${k}@ = ${v}`);
    if (view.status === S.SUCCEEDED) card.append(el("p", { class: "done", text: "Done." + (chosen.length ? " " + chosen.join(", ") + "." : "") }));
    else if (view.status === S.CANCELLED) card.append(el("p", { text: "Cancelled. " + (view.error || "") }));
    else card.append(el("p", { text: "The errand failed: " + (view.error || "") }));
    for (const p of view.placements || [])
      card.append(el("p", { class: "meta", text: `${p.item} placed on ${placeName(p.frame)} at x ${p.x.toFixed(2)} m, y ${p.y.toFixed(2)} m, turned ${p.yaw.toFixed(0)}°.` }));
    return card;
  }

  function actionsBar(view) {
    if (!OPEN.has(view.status) || view.corrected_by) return null;
    return el("div", { class: "run-actions" },
      el("button", { class: "danger", type: "button", text: "Cancel this errand", onclick: async (e) => {
        e.target.disabled = true;
        try { await api("POST", `/api/runs/${view.run_id}/cancel`); } catch (err) { showError(err.message); }
        refresh(view.run_id);
        loadRunsSoon();
      } }));
  }

  // ------------------------------------------------------------------ composer

  async function send(event) {
    event.preventDefault();
    const box = $("#instruction");
    const instruction = box.value.trim();
    if (!instruction) return;
    $("#send").disabled = true;
    try {
      const started = await api("POST", "/api/errands", { instruction });
      box.value = "";
      await loadRuns();
      select(started.run_id);
    } catch (err) {
      showError(err.message);
    } finally {
      $("#send").disabled = false;
    }
  }

  document.addEventListener("DOMContentLoaded", () => {
    $("#login-form").addEventListener("submit", (e) => { e.preventDefault(); signIn($("#token").value); });
    $("#composer").addEventListener("submit", send);
    $("#instruction").addEventListener("keydown", (e) => {
      if (e.key === "Enter" && !e.shiftKey) { e.preventDefault(); $("#composer").requestSubmit(); }
    });
    $("#history-toggle").addEventListener("click", toggleHistory);
    $("#new-errand").addEventListener("click", () => { newErrand(); closeHistory(); });
    $("#sign-out").addEventListener("click", () => signOut(""));
    const fragment = new URLSearchParams(location.hash.slice(1));
    if (fragment.get("token")) {
      state.token = fragment.get("token");
      history.replaceState(null, "", location.pathname);
    }
    if (state.token) signIn(state.token); else signOut("");
  });
})();

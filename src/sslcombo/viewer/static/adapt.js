// The adaptation panel: what the AI's online adaptation had learnt after this episode (the
// redirect law, each robot's kicker gain, the spin the ball keeps, the ball's friction; kicks
// accepted and rejected so far) and this episode's verdicts on the kicks it observed. The data
// come from the recording's meta.adapt through the server (viewer/adapt_view.py); hidden when
// the episode did not adapt.
"use strict";

(function () {
  const fmt = (v, d = 3) => (v === null || v === undefined ? "–" : Number(v).toFixed(d));
  const pm = (p, d = 3) => (p ? `${fmt(p[0], d)} ± ${fmt(p[1], d)}` : "–");

  function row(table, name, value, key) {
    const tr = document.createElement("tr");
    if (key) tr.dataset.key = key;
    const th = document.createElement("th"); th.textContent = name;
    const td = document.createElement("td"); td.textContent = value;
    tr.append(th, td); table.appendChild(tr);
  }

  // section: the panel (shown or hidden); info: its table; list: the verdicts' list
  function renderAdapt(section, info, list, a) {
    info.replaceChildren(); list.replaceChildren();
    section.classList.toggle("hidden", !a);
    if (!a) return;
    row(info, "normal damping", pm(a.normal_damping), "normal_damping");
    row(info, "tangential keep", pm(a.tangential_keep), "tangential_keep");
    for (const [r, g] of Object.entries(a.kick_gain || {})) row(info, `kick gain #${r}`, pm(g), `kick_gain:${r}`);
    row(info, "spin kept", pm(a.spin_kept, 2), "spin_kept");
    if (a.ball) for (const [k, v] of Object.entries(a.ball)) row(info, `ball ${k.replace(/_/g, " ")}`, fmt(v), `ball:${k}`);
    else row(info, "ball friction", "not fitted yet (needs 3 passes)", "ball");
    row(info, "kicks used / rejected", `${a.accepted ?? "–"} / ${a.rejected ?? "–"} (all episodes)`, "counts");
    for (const k of a.kicks || []) {
      const li = document.createElement("li");
      li.className = k.accepted ? "accepted" : "rejected";
      li.textContent = `${fmt(k.t, 2)} s robot ${k.robot_id ?? "?"}: ${k.accepted ? "accepted" : "rejected"}` +
        (k.nis === null ? "" : `, NIS ${fmt(k.nis, 2)}`) + (k.reason ? ` (${k.reason})` : "");
      list.appendChild(li);
    }
    if (a.kicks_left_out) {
      const li = document.createElement("li"); li.textContent = `… ${a.kicks_left_out} more`; list.appendChild(li);
    }
    for (const [why, n] of Object.entries(a.skipped || {})) {
      const li = document.createElement("li"); li.className = "skipped"; li.textContent = `not used: ${why} × ${n}`;
      list.appendChild(li);
    }
    if (!list.children.length) {
      const li = document.createElement("li"); li.textContent = "no kick observed in this episode"; list.appendChild(li);
    }
  }

  window.sslParts = Object.assign(window.sslParts || {}, { renderAdapt });
})();

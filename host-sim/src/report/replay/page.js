"use strict";
// Animates the frames of #replay-data (host_sim::report::replay::Replay).
// `#frame=N` opens frame N; `#selftest` or `#selftest=K` presses the
// controls itself and writes what happened into attributes of <html>
// (host-sim/tests/replay_browser.rs reads them with chromium --dump-dom).
(function () {
  const $ = (id) => document.getElementById(id);
  const root = document.documentElement;
  const replay = JSON.parse($("replay-data").textContent);
  const frames = replay.frames;
  const ground = replay.ground;
  const style = getComputedStyle(root);
  const colour = (name) => style.getPropertyValue("--" + name).trim();

  // Cells as large as fit in about 640 x 480 pixels, but readable.
  const cell = Math.max(8, Math.min(30, Math.floor(Math.min(640 / ground.width, 480 / ground.height))));
  const canvas = $("world");
  const pixels = window.devicePixelRatio || 1;
  canvas.width = ground.width * cell * pixels;
  canvas.height = ground.height * cell * pixels;
  canvas.style.width = ground.width * cell + "px";
  canvas.style.height = ground.height * cell + "px";
  const pen = canvas.getContext("2d");
  pen.scale(pixels, pixels);

  const about = replay.about;
  $("about").textContent =
    about.mode + " controller (" + about.numeric + " strengths) from " + about.rules +
    ", on " + about.map + ", world seed " + about.seed + ": " + frames.length + " cycles, " +
    replay.correct + " correct moves, " + replay.catches + " objects caught, " +
    replay.losses + " lost.";
  root.setAttribute("data-frames", String(frames.length));
  $("scrub").max = String(frames.length);

  const chebyshev = (a, b) => Math.max(Math.abs(a[0] - b[0]), Math.abs(a[1] - b[1]));
  const centre = (p) => [p[0] * cell + cell / 2, p[1] * cell + cell / 2];

  function drawGround() {
    pen.fillStyle = "#fafafa";
    pen.fillRect(0, 0, ground.width * cell, ground.height * cell);
    for (let y = 0; y < ground.height; y++) {
      for (let x = 0; x < ground.width; x++) {
        const near = chebyshev([x, y], ground.goal);
        if (near <= ground.lost_radius) {
          pen.fillStyle = colour("lost");
        } else if (near <= ground.emergency_radius) {
          pen.fillStyle = colour("emergency");
        } else {
          continue;
        }
        pen.fillRect(x * cell, y * cell, cell, cell);
      }
    }
    pen.strokeStyle = "#ddd";
    pen.lineWidth = 1;
    pen.beginPath();
    for (let x = 1; x < ground.width; x++) {
      pen.moveTo(x * cell + 0.5, 0);
      pen.lineTo(x * cell + 0.5, ground.height * cell);
    }
    for (let y = 1; y < ground.height; y++) {
      pen.moveTo(0, y * cell + 0.5);
      pen.lineTo(ground.width * cell, y * cell + 0.5);
    }
    pen.stroke();
    pen.fillStyle = colour("obstacle");
    for (const [x, y] of ground.obstacles) pen.fillRect(x * cell, y * cell, cell, cell);
    for (const [place, name] of [[ground.goal, "goal"], [ground.lair, "lair"]]) {
      pen.fillStyle = colour(name);
      pen.fillRect(place[0] * cell + 1, place[1] * cell + 1, cell - 2, cell - 2);
      pen.strokeStyle = "#333";
      pen.strokeRect(place[0] * cell + 1.5, place[1] * cell + 1.5, cell - 3, cell - 3);
    }
  }

  // Last and with a white halo, as in path.svg, so that nothing hides
  // them; small in a corner when the robot or the object stands there.
  function drawLabels(frame) {
    pen.textAlign = "center";
    pen.textBaseline = "middle";
    pen.lineWidth = 3;
    pen.strokeStyle = "#fff";
    pen.fillStyle = "#222";
    for (const [place, label] of [[ground.goal, "G"], [ground.lair, "L"]]) {
      const taken = [frame.robot, frame.object].some((p) => p[0] === place[0] && p[1] === place[1]);
      const [x, y] = taken ? [place[0] * cell + cell * 0.2, place[1] * cell + cell * 0.2] : centre(place);
      pen.font = "bold " + Math.round(cell * (taken ? 0.38 : 0.6)) + "px sans-serif";
      pen.strokeText(label, x, y + 1);
      pen.fillText(label, x, y + 1);
    }
  }

  // The cells of this episode so far, through frame `at`.
  function trail(at, which) {
    const cells = [];
    for (let i = at; i >= 0 && frames[i].episode === frames[at].episode; i--) cells.unshift(frames[i][which]);
    return cells;
  }

  function drawTrail(cells, shade, shift) {
    if (cells.length < 2) return;
    pen.strokeStyle = shade;
    pen.globalAlpha = 0.55;
    pen.lineWidth = Math.max(1.5, cell / 10);
    pen.lineJoin = "round";
    pen.beginPath();
    cells.forEach((c, i) => {
      const [x, y] = centre(c);
      if (i === 0) pen.moveTo(x + shift, y + shift);
      else pen.lineTo(x + shift, y + shift);
    });
    pen.stroke();
    pen.globalAlpha = 1;
  }

  function drawArrow(from, reach, shade) {
    const [x0, y0] = centre(from);
    const x1 = x0 + reach[0] * cell;
    const y1 = y0 + reach[1] * cell;
    const angle = Math.atan2(y1 - y0, x1 - x0);
    const head = Math.max(6, cell * 0.4);
    pen.strokeStyle = shade;
    pen.fillStyle = shade;
    pen.lineWidth = Math.max(2, cell / 7);
    pen.beginPath();
    pen.moveTo(x0, y0);
    pen.lineTo(x1 - Math.cos(angle) * head * 0.8, y1 - Math.sin(angle) * head * 0.8);
    pen.stroke();
    pen.beginPath();
    pen.moveTo(x1, y1);
    pen.lineTo(x1 - head * Math.cos(angle - 0.45), y1 - head * Math.sin(angle - 0.45));
    pen.lineTo(x1 - head * Math.cos(angle + 0.45), y1 - head * Math.sin(angle + 0.45));
    pen.closePath();
    pen.fill();
  }

  function drawFrame(at) {
    const frame = frames[at];
    drawGround();
    drawTrail(trail(at, "object"), colour("object"), 2);
    drawTrail(trail(at, "robot"), colour("robot"), -2);
    const inset = Math.max(2, cell * 0.18);
    pen.fillStyle = colour("object");
    pen.fillRect(frame.object[0] * cell + inset, frame.object[1] * cell + inset, cell - 2 * inset, cell - 2 * inset);
    pen.strokeStyle = "#333";
    pen.lineWidth = 1.5;
    pen.strokeRect(frame.object[0] * cell + inset, frame.object[1] * cell + inset, cell - 2 * inset, cell - 2 * inset);
    const [rx, ry] = centre(frame.robot);
    pen.beginPath();
    pen.arc(rx, ry, cell * 0.38, 0, 2 * Math.PI);
    pen.fillStyle = colour("robot");
    pen.fill();
    pen.lineWidth = 2;
    pen.strokeStyle = "#fff";
    pen.stroke();
    drawArrow(frame.robot, frame.reach, colour(frame.correct ? "right" : "wrong"));
    drawLabels(frame);
  }

  const verdict = (right) =>
    right === null ? ["absent", ""] : right ? ["right", "\u2713 right"] : ["wrong", "\u2717 wrong"];

  function cellOf(row, text, kind) {
    const td = document.createElement("td");
    td.textContent = text;
    if (kind) td.className = kind;
    row.appendChild(td);
  }

  function describe(at) {
    const frame = frames[at];
    $("when").textContent = "Episode " + frame.episode + ", cycle " + frame.cycle;
    $("ended").textContent = frame.ended
      ? "This cycle " + frame.ended + "; the next frame starts episode " + (frame.episode + 1) + "."
      : "";
    $("senses").textContent = frame.senses;
    const body = $("posts").tBodies[0];
    body.replaceChildren();
    replay.systems.forEach((system, i) => {
      const post = frame.posts[i];
      const row = document.createElement("tr");
      row.title = system.name + " posts " + system.role;
      cellOf(row, system.name);
      if (post.says === null) {
        cellOf(row, "");
        cellOf(row, "not in this controller", "absent");
        cellOf(row, "");
      } else {
        const same = post.same_as.length ? " (= " + post.same_as.map((name) => name + "'s").join(" and ") + ")" : "";
        cellOf(row, String(system.level));
        cellOf(row, post.says + same);
        cellOf(row, post.bits, "bits");
      }
      const [kind, text] = verdict(post.right);
      cellOf(row, text, kind);
      const rule = post.rule === null ? "none" : post.rule_text === null ? String(post.rule) : post.rule + ": " + post.rule_text;
      cellOf(row, post.says === null ? "" : rule, post.rule === null ? "absent" : "rule");
      body.appendChild(row);
    });
    const move = $("move");
    move.replaceChildren();
    const label = document.createElement("span");
    label.className = "key";
    label.textContent = "move ";
    const judged = document.createElement("span");
    judged.className = frame.correct ? "right" : "wrong";
    judged.textContent = " " + (frame.correct ? "\u2713 correct" : "\u2717 wrong");
    move.append(label, frame.action, judged);
    $("teacher").textContent = "The teacher's correct moves here: " + frame.teacher + ".";
  }

  let index = 0;
  let timer = null;

  function show(at) {
    index = Math.max(0, Math.min(frames.length - 1, at));
    drawFrame(index);
    describe(index);
    const shown = index + 1;
    $("counter").textContent = "frame " + shown + " / " + frames.length;
    $("scrub").value = String(shown);
    root.setAttribute("data-frame", String(shown));
  }

  function pause() {
    if (timer !== null) clearInterval(timer);
    timer = null;
    $("play").textContent = "play";
  }

  function play() {
    if (index === frames.length - 1) show(0);
    pause();
    timer = setInterval(() => {
      if (index === frames.length - 1) pause();
      else show(index + 1);
    }, 1000 / Number($("speed").value));
    $("play").textContent = "pause";
  }

  const step = (by) => () => {
    pause();
    show(index + by);
  };
  $("first").addEventListener("click", () => { pause(); show(0); });
  $("back").addEventListener("click", step(-1));
  $("forward").addEventListener("click", step(1));
  $("last").addEventListener("click", () => { pause(); show(frames.length - 1); });
  $("play").addEventListener("click", () => (timer === null ? play() : pause()));
  $("speed").addEventListener("change", () => { if (timer !== null) play(); });
  $("scrub").addEventListener("input", () => { pause(); show(Number($("scrub").value) - 1); });
  document.addEventListener("keydown", (event) => {
    const keys = { " ": "play", ArrowLeft: "back", ArrowRight: "forward", Home: "first", End: "last" };
    if (!(event.key in keys) || event.target.tagName === "SELECT") return;
    event.preventDefault();
    $(keys[event.key]).click();
  });

  function selftest(presses) {
    const note = (name, value) => root.setAttribute("data-" + name, String(value));
    show(0);
    for (let i = 0; i < presses; i++) $("forward").click();
    $("back").click();
    note("stepped-to", index + 1);
    note("counter", $("counter").textContent);
    $("play").click();
    setTimeout(() => {
      $("play").click();
      note("played-to", index + 1);
      note("selftest", "done");
    }, 1500);
  }

  const hash = /^#(frame|selftest)(?:=(\d+))?$/.exec(location.hash);
  if (hash && hash[1] === "selftest") {
    selftest(hash[2] === undefined ? 5 : Number(hash[2]));
  } else {
    show(hash && hash[2] !== undefined ? Number(hash[2]) - 1 : 0);
  }
})();

// The page of `inbetween serve`: the frame on a canvas at the film's size, the timeline, the exposure
// sheet, and `window.inbetween`, the API tests and users drive it with (README.md, "Serve").
"use strict";
(() => {
  const $ = (id) => document.getElementById(id);
  const canvas = $("frame");
  const context = canvas.getContext("2d");
  const api = new EventTarget();
  const state = {
    frame: 0, // the playhead
    painted: -1, // the frame on the canvas
    frames: 0,
    rate: 24,
    width: 1, // the film's size: the canvas shows it at `zoom`, from a frame drawn at `drawn` of it
    height: 1,
    drawn: 1,
    playing: false,
    zoom: "fit",
    status: null,
    sheet: 0, // the version of the frames shown
    opaque: true,
    late: 0, // frames shown more than a frame's time late while playing
    sound: false, // the film has sound
  };
  // The film's sound (`/sound.wav`, mixed as `render --sound` mixes it), played with the frames: started
  // at the playhead's time, paused while a frame four frames late is waited for, and put back on the
  // playhead whenever it drifts by two frames or the film loops.
  const audio = new Audio();
  let audioVersion = -1;
  const soundOn = () => state.sound && $("sound").checked;
  function startSound() {
    if (!soundOn() || !state.playing) return;
    if (audioVersion !== state.sheet) {
      audioVersion = state.sheet;
      audio.src = `/sound.wav?v=${state.sheet}`;
    }
    audio.currentTime = state.frame / state.rate;
    audio.play().catch(() => {});
  }
  // Frames by URL: a promise of the decoded image, and the images already decoded. Bounded; the
  // entries used longest ago go first.
  const pending = new Map();
  const ready = new Map();
  const KEEP = 48;
  const AHEAD = 12;
  let asked = 0; // paints asked for, in order
  let shown = 0; // the latest of them painted

  function look() {
    const q = [];
    if ($("transparent").checked) q.push("transparent=1");
    if ($("skeletons").checked) q.push("skeletons=1");
    if ($("pass").value !== "composite") q.push("pass=" + $("pass").value);
    if ($("onion").checked) {
      const clamp = (v, lo, hi) => Math.min(hi, Math.max(lo, Math.round(Number(v) || lo)));
      q.push("onion=" + clamp($("onion-count").value, 1, 10));
      q.push("every=" + clamp($("onion-every").value, 1, 1000));
    }
    // Shown smaller than 1:1, a frame is drawn at the size shown (not resampled here); the onion
    // sheet is drawn whole.
    if (state.drawn < 1 && !$("onion").checked) q.push("scale=" + state.drawn);
    return q.length ? "&" + q.join("&") : "";
  }

  const url = (n) => `/frame/${n}.png?v=${state.sheet}${look()}`;

  function forget(map, u) {
    const entry = map.get(u);
    map.delete(u);
    return entry;
  }

  function image(n) {
    const u = url(n);
    let p = forget(pending, u);
    if (!p) {
      p = fetch(u, { cache: "no-store" })
        .then((r) => {
          if (!r.ok) throw new Error(`frame ${n}: ${r.status}`);
          return r.blob();
        })
        // The default options decode fastest; a PNG without colour chunks is sRGB, as the canvas is,
        // so its pixels land unchanged (the browser test compares them with render's).
        .then((blob) => createImageBitmap(blob))
        .then((bitmap) => {
          if (pending.has(u)) ready.set(u, bitmap);
          else bitmap.close();
          return bitmap;
        });
      p.catch(() => forget(pending, u));
    }
    pending.set(u, p);
    while (pending.size > KEEP) {
      const oldest = pending.keys().next().value;
      forget(pending, oldest);
      const bitmap = forget(ready, oldest);
      if (bitmap) bitmap.close();
    }
    return p;
  }

  function clearImages() {
    for (const bitmap of ready.values()) bitmap.close();
    ready.clear();
    pending.clear();
  }

  function draw(bitmap, n) {
    if (canvas.width !== bitmap.width || canvas.height !== bitmap.height) {
      canvas.width = bitmap.width;
      canvas.height = bitmap.height;
    }
    context.clearRect(0, 0, canvas.width, canvas.height);
    context.drawImage(bitmap, 0, 0);
    state.painted = n;
    const time = performance.timeOrigin + performance.now();
    api.dispatchEvent(new CustomEvent("paint", { detail: { frame: n, sheet: state.sheet, time } }));
  }

  async function paint(n) {
    const mine = ++asked;
    let bitmap;
    try {
      bitmap = await image(n);
    } catch (e) {
      return false;
    }
    // A later paint already landed (scrubbing): this one is stale.
    if (mine < shown || n !== state.frame) return false;
    shown = mine;
    draw(bitmap, n);
    return true;
  }

  function showPlayhead(n) {
    $("timeline").value = n;
    $("number").value = n;
    const rows = $("xsheet").tBodies[0].rows;
    const old = $("xsheet").querySelector("tr.current");
    if (old) old.classList.remove("current");
    const row = rows[n];
    if (row) {
      row.classList.add("current");
      const box = $("sheet");
      const top = row.offsetTop - box.clientHeight / 2;
      if (row.offsetTop < box.scrollTop + 24 || row.offsetTop > box.scrollTop + box.clientHeight - 24) {
        box.scrollTop = top;
      }
    }
  }

  function seek(n) {
    if (state.frames === 0) return Promise.resolve(false);
    n = Math.max(0, Math.min(state.frames - 1, Math.round(Number(n) || 0)));
    state.frame = n;
    showPlayhead(n);
    return paint(n);
  }

  // Playback: every frame in order at the film's rate; a frame not decoded in time is waited for
  // (counted in `late`), never skipped.
  let clock = 0;
  let lastShown = 0; // when the last frame was shown while playing
  function tick(now) {
    if (!state.playing) return;
    // A frame that throws (a bitmap closed under it, say) must not end playback: the loop goes on.
    try {
      step(now);
    } catch (e) {
      console.error("inbetween playback:", e);
    }
    requestAnimationFrame(tick);
  }

  function step(now) {
    const period = 1000 / state.rate;
    if (now - clock >= period) {
      const next = (state.frame + 1) % state.frames;
      const bitmap = ready.get(url(next));
      if (bitmap) {
        if (now - clock >= 2 * period) state.late++;
        clock = Math.max(clock + period, now - period);
        state.frame = next;
        showPlayhead(next);
        shown = ++asked;
        draw(bitmap, next);
        lastShown = now;
        const drift = Math.abs(audio.currentTime - next / state.rate);
        if (soundOn() && (audio.paused || next === 0 || drift > 2 / state.rate)) startSound();
      } else if (soundOn() && !audio.paused && now - lastShown >= 4 * period) {
        // Frames stalled (a frame still drawing): the sound waits for them.
        audio.pause();
      }
    }
    for (let i = 1; i <= AHEAD; i++) image((state.frame + i) % state.frames);
  }

  function play() {
    if (state.playing || state.frames === 0) return;
    state.playing = true;
    $("play").textContent = "\u23F8";
    clock = lastShown = performance.now();
    startSound();
    requestAnimationFrame(tick);
  }

  function pause() {
    state.playing = false;
    audio.pause();
    $("play").textContent = "\u25B6";
  }

  // The scale the film is shown at, and the size frames are drawn at for it: the shown scale
  // rounded up to a sixteenth (so a window resized a little draws nothing again), 1 from 1:1 up.
  function applyZoom() {
    const box = $("viewport");
    let scale = Number(state.zoom);
    if (state.zoom === "fit") {
      scale = Math.min((box.clientWidth - 24) / state.width, (box.clientHeight - 24) / state.height);
      if (!(scale > 0)) scale = 1;
    }
    canvas.style.width = `${state.width * scale}px`;
    canvas.style.height = `${state.height * scale}px`;
    canvas.classList.toggle("magnified", scale > 1);
    const option = [...$("zoom").options].find((o) => o.value === String(state.zoom));
    if (option) $("zoom").value = option.value;
    const drawn = Math.min(1, Math.ceil(scale * 16) / 16);
    if (drawn !== state.drawn) {
      state.drawn = drawn;
      return true;
    }
    return false;
  }

  function zoom(z) {
    const value = z === "fit" ? "fit" : Number(z);
    if (value !== "fit" && !(value > 0)) return Promise.resolve(false);
    state.zoom = value;
    return applyZoom() ? seek(state.frame) : Promise.resolve(true);
  }

  function cell(run) {
    const td = document.createElement("td");
    td.className = run.kind;
    if (run.kind === "key") {
      if (run.play) {
        const play = document.createElement("span");
        play.className = "play";
        play.textContent = "\u25B8";
        play.title = `played from sequence ${run.play}`;
        td.append(play);
      }
      td.append(run.drawing);
    } else if (run.kind === "tween") {
      td.textContent = "\u00B7";
      td.title = `${run.drawing} \u2192 ${run.to}`;
    } else {
      td.textContent = "\u2502";
      td.title = run.kind === "hold" ? `${run.drawing} held` : `${run.drawing} stays`;
    }
    if (run.law && run.kind !== "tween") {
      const law = document.createElement("span");
      law.className = "law";
      law.textContent = run.law;
      td.append(law);
    }
    td.dataset.drawing = run.drawing;
    return td;
  }

  function buildSheet(xsheet) {
    const table = $("xsheet");
    const head = document.createElement("tr");
    head.append(Object.assign(document.createElement("th"), { textContent: "frame" }));
    // The dialogue as `sheet --xsheet` shows it: the sound's loudness and names, each lip-synced
    // cel's phonemes where they change.
    const dialogue = xsheet.dialogue;
    if (dialogue) head.append(Object.assign(document.createElement("th"), { textContent: "dialogue" }));
    for (const lip of xsheet.phonemes) {
      head.append(Object.assign(document.createElement("th"), { textContent: lip.cel, title: `${lip.cel}'s phonemes` }));
    }
    for (const cel of xsheet.cels) {
      head.append(Object.assign(document.createElement("th"), { textContent: cel.name, title: `level ${cel.level}` }));
    }
    const rows = [];
    for (let n = 0; n < xsheet.frames; n++) {
      const tr = document.createElement("tr");
      tr.dataset.frame = n;
      tr.append(Object.assign(document.createElement("td"), { className: "n", textContent: n }));
      if (dialogue) {
        const td = Object.assign(document.createElement("td"), { className: "dialogue" });
        const wave = Object.assign(document.createElement("span"), { className: "wave" });
        wave.style.width = `${Math.round((dialogue.peaks[n] || 0) * 100)}%`;
        const starting = dialogue.sounds.filter((s) => s.start === n).map((s) => s.name);
        td.append(wave, Object.assign(document.createElement("span"), { className: "said", textContent: starting.join(" ") }));
        td.title = dialogue.sounds.filter((s) => s.start <= n && n < s.end).map((s) => s.name).join(", ");
        tr.append(td);
      }
      for (const lip of xsheet.phonemes) {
        const mark = lip.marks.find(([f]) => f === n);
        tr.append(Object.assign(document.createElement("td"), { className: "phoneme", textContent: mark ? mark[1] : "" }));
      }
      rows.push(tr);
    }
    for (const cel of xsheet.cels) {
      for (const run of cel.runs) {
        for (let n = run.start; n < run.end && n < rows.length; n++) {
          // A run's first row carries its law and its sequence; the others continue it.
          rows[n].append(cell(n === run.start ? run : { ...run, law: undefined, play: undefined }));
        }
      }
    }
    table.tHead.replaceChildren(head);
    table.tBodies[0].replaceChildren(...rows);
    showPlayhead(state.frame);
  }

  let sheetText = "";
  async function loadSheet(version) {
    try {
      const response = await fetch(`/sheet.json?v=${version}`, { cache: "no-store" });
      const text = await response.text();
      // An edit that moved no key or drawing leaves the table as it is.
      if (version !== state.sheet || text === sheetText) return;
      const xsheet = JSON.parse(text);
      if (!xsheet) return;
      sheetText = text;
      buildSheet(xsheet);
    } catch (e) {
      // The next status brings it again.
    }
  }

  function onStatus(status) {
    state.status = status;
    $("connection").textContent = "";
    const diagnostics = $("diagnostics");
    diagnostics.textContent = status.diagnostics;
    diagnostics.hidden = status.errors === 0;
    $("warnings").textContent = status.warnings;
    $("warnings").hidden = status.warnings === "";
    if (status.film && status.sheet !== state.sheet) {
      const film = status.film;
      state.sheet = status.sheet;
      state.rate = film.rate > 0 ? film.rate : 24;
      state.frames = film.frames;
      state.opaque = film.opaque;
      state.width = film.width;
      state.height = film.height;
      state.sound = film.sound;
      $("sound").disabled = !film.sound;
      if (state.playing) startSound();
      applyZoom();
      document.title = `${film.title} \u2014 inbetween`;
      $("title").textContent = film.title;
      $("count").textContent = film.frames;
      $("timeline").max = Math.max(0, film.frames - 1);
      $("number").max = Math.max(0, film.frames - 1);
      checker();
      clearImages();
      // The frame first: the table, rebuilt on the same thread, waits until it is painted.
      const version = status.sheet;
      seek(Math.min(state.frame, film.frames - 1)).finally(() => loadSheet(version));
    }
    api.dispatchEvent(new CustomEvent("status", { detail: status }));
  }

  function checker() {
    canvas.classList.toggle("checker", $("transparent").checked || !state.opaque);
  }

  function onLookChange() {
    checker();
    seek(state.frame);
  }

  // Click to source: what the frame shows under a point of its pixels, named by the server (which,
  // under the language server, also shows it in the editor).
  let picked = null;
  async function pick(x, y) {
    const n = state.painted;
    if (n < 0) return null;
    let hit = null;
    try {
      const response = await fetch(`/hit.json?frame=${n}&x=${x}&y=${y}`, { cache: "no-store" });
      if (response.ok) hit = await response.json();
    } catch (e) {
      return null;
    }
    picked = hit;
    const out = $("picked");
    out.hidden = false;
    out.textContent = hit
      ? `${hit.cel} \u00B7 ${hit.drawing} \u00B7 ${hit.kind} ${hit.index + 1} \u2014 ${hit.file}:${hit.line}:${hit.column}`
      : "nothing drawn here";
    api.dispatchEvent(new CustomEvent("pick", { detail: hit }));
    return hit;
  }

  canvas.addEventListener("click", (e) => {
    const box = canvas.getBoundingClientRect();
    const x = ((e.clientX - box.left) / box.width) * state.width;
    const y = ((e.clientY - box.top) / box.height) * state.height;
    pick(x.toFixed(2), y.toFixed(2));
  });

  function connect() {
    const events = new EventSource("/events");
    events.addEventListener("status", (e) => onStatus(JSON.parse(e.data)));
    // The editor's cursor is on a key: show its frame.
    events.addEventListener("seek", (e) => {
      const cue = JSON.parse(e.data);
      pause();
      seek(cue.frame);
      api.dispatchEvent(new CustomEvent("cue", { detail: cue }));
    });
    events.onerror = () => {
      $("connection").textContent = "reconnecting\u2026";
    };
  }

  document.addEventListener("keydown", (e) => {
    if (e.target === $("number") && e.key !== "Home" && e.key !== "End") return;
    const moves = {
      ArrowLeft: () => seek(state.frame - 1),
      ArrowRight: () => seek(state.frame + 1),
      Home: () => seek(0),
      End: () => seek(state.frames - 1),
      " ": () => (state.playing ? pause() : play()),
    };
    const move = moves[e.key];
    if (!move) return;
    e.preventDefault();
    if (e.key !== " ") pause();
    move();
  });
  $("timeline").addEventListener("input", (e) => {
    pause();
    seek(e.target.value);
  });
  $("number").addEventListener("change", (e) => seek(e.target.value));
  $("play").addEventListener("click", () => (state.playing ? pause() : play()));
  $("zoom").addEventListener("change", (e) => zoom(e.target.value));
  $("sound").addEventListener("change", () => (soundOn() ? startSound() : audio.pause()));
  for (const id of ["transparent", "skeletons", "pass", "onion", "onion-count", "onion-every"]) {
    $(id).addEventListener("change", onLookChange);
  }
  $("xsheet").addEventListener("click", (e) => {
    const row = e.target.closest("tr[data-frame]");
    if (row) {
      pause();
      seek(Number(row.dataset.frame));
    }
  });
  // At fit, the frame follows the viewport's size: the window's, and the exposure sheet's width
  // beside it, which changes when the sheet is built after the first frame.
  new ResizeObserver(() => state.zoom === "fit" && applyZoom() && seek(state.frame)).observe($("viewport"));

  Object.defineProperties(api, {
    frame: { get: () => state.frame, enumerable: true },
    painted: { get: () => state.painted, enumerable: true },
    frames: { get: () => state.frames, enumerable: true },
    rate: { get: () => state.rate, enumerable: true },
    playing: { get: () => state.playing, enumerable: true },
    diagnostics: { get: () => (state.status ? state.status.diagnostics : ""), enumerable: true },
    warnings: { get: () => (state.status ? state.status.warnings : ""), enumerable: true },
    version: { get: () => state.sheet, enumerable: true },
    late: { get: () => state.late, enumerable: true },
    scale: { get: () => canvas.getBoundingClientRect().width / state.width, enumerable: true },
    drawn: { get: () => state.drawn, enumerable: true },
    sound: {
      get: () => ({
        on: soundOn(),
        playing: !audio.paused,
        time: audio.currentTime,
        error: audio.error ? audio.error.message || String(audio.error.code) : "",
        ready: audio.readyState,
      }),
      enumerable: true,
    },
    picked: { get: () => picked, enumerable: true },
  });
  api.pick = pick;
  api.seek = seek;
  api.play = play;
  api.pause = pause;
  api.zoom = zoom;
  window.inbetween = api;
  connect();
})();

// The toonface viewer: draws the posed scene the animator sends over its
// WebSocket (holes cut out as its stencil does), shows the motors and
// speech, and sends what is typed as records.
"use strict";

const canvas = document.getElementById("face");
const ctx = canvas.getContext("2d");
// Offscreen: the union of the holes, of the face and holes, and a layer
// for a polygon that is drawn only inside or outside them.
const holes = document.createElement("canvas");
const marked = document.createElement("canvas");
const layer = document.createElement("canvas");
const params = new URLSearchParams(location.search);
if (params.has("bare")) document.getElementById("side").classList.add("hidden");

let ws = null;
let scene = null;
let frames = 0;

function log(line) {
  const el = document.getElementById("log");
  el.textContent += line + "\n";
  el.scrollTop = el.scrollHeight;
}

function status(text) {
  document.getElementById("status").textContent = text;
}

function path(points) {
  const p = new Path2D();
  for (let i = 0; i + 1 < points.length; i += 2) {
    if (i === 0) p.moveTo(points[0], points[1]);
    else p.lineTo(points[i], points[i + 1]);
  }
  p.closePath();
  return p;
}

// Draws `scene` ({w, h, bg, faces: [[[mode, colour, [x, y, ...]], ...]]})
// scaled to fit the canvas, in order, each face with its own holes.
function draw() {
  if (!scene) return;
  const dpr = window.devicePixelRatio || 1;
  const cw = Math.round(canvas.clientWidth * dpr), ch = Math.round(canvas.clientHeight * dpr);
  for (const c of [canvas, holes, marked, layer]) {
    if (c.width !== cw || c.height !== ch) { c.width = cw; c.height = ch; }
  }
  const s = Math.min(cw / scene.w, ch / scene.h);
  const ox = (cw - scene.w * s) / 2, oy = (ch - scene.h * s) / 2;
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.fillStyle = scene.bg;
  ctx.fillRect(0, 0, cw, ch);
  const h = holes.getContext("2d"), m = marked.getContext("2d"), l = layer.getContext("2d");
  const through = (mask, op, colour, p) => {
    // The polygon on the layer, kept inside (or cut out of) the mask.
    l.setTransform(1, 0, 0, 1, 0, 0);
    l.globalCompositeOperation = "source-over";
    l.clearRect(0, 0, cw, ch);
    l.setTransform(s, 0, 0, s, ox, oy);
    l.fillStyle = colour;
    l.fill(p, "nonzero");
    l.setTransform(1, 0, 0, 1, 0, 0);
    l.globalCompositeOperation = op;
    l.drawImage(mask, 0, 0);
    l.globalCompositeOperation = "source-over";
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(layer, 0, 0);
  };
  for (const face of scene.faces) {
    for (const c of [h, m]) {
      c.setTransform(1, 0, 0, 1, 0, 0);
      c.clearRect(0, 0, cw, ch);
      c.setTransform(s, 0, 0, s, ox, oy);
      c.fillStyle = "#fff";
    }
    for (const [mode, colour, points] of face) {
      const p = path(points);
      switch (mode) {
        case "M": // a hole: drawn, and marked
          ctx.setTransform(s, 0, 0, s, ox, oy);
          ctx.fillStyle = colour;
          ctx.fill(p, "nonzero");
          h.fill(p, "nonzero");
          m.fill(p, "nonzero");
          break;
        case "I": // only inside the holes
          through(holes, "destination-in", colour, p);
          break;
        case "O": // outside the holes, marking the face
          through(holes, "destination-out", colour, p);
          m.fill(p, "nonzero");
          break;
        case "F": // inside the face or the holes
          through(marked, "destination-in", colour, p);
          break;
        default: // anywhere
          ctx.setTransform(s, 0, 0, s, ox, oy);
          ctx.fillStyle = colour;
          ctx.fill(p, "nonzero");
      }
    }
  }
  frames += 1;
  document.body.dataset.frames = String(frames);
}

function showState(state) {
  const rows = state.motors.map((m) =>
    `<tr><td>${m.code}</td><td class="v">${m.value.toFixed(1)}</td><td class="v">${m.target.toFixed(1)}</td></tr>`);
  document.getElementById("motors").innerHTML =
    "<tr><td>motor</td><td class=v>value</td><td class=v>target</td></tr>" + rows.join("");
  const sp = state.speech || {};
  document.getElementById("speech").textContent = sp.speaking
    ? `speaking: ${sp.text || ""}` : "not speaking";
  document.body.dataset.frame = String(state.frame);
}

function connect(secret) {
  if (ws) ws.close();
  status("connecting…");
  ws = new WebSocket(`ws://${location.host}/ws/view`);
  ws.onopen = () => {
    status(`connected to ${location.host}`);
    if (secret) ws.send(`! auth ${secret}`);
  };
  ws.onclose = (e) => status(`closed${e.reason ? ": " + e.reason : ""}`);
  ws.onmessage = (e) => {
    const text = e.data;
    if (text.startsWith("SCENE ")) {
      scene = JSON.parse(text.slice(6));
      requestAnimationFrame(draw);
    } else if (text.startsWith("{") && text.includes("\"motors\":[{\"code\"") && text.includes("\"pending\"")) {
      // `? state` (its motors have values and pending slices; `? motors`'
      // have ranges).
      showState(JSON.parse(text));
    } else {
      log(text);
    }
  };
}

setInterval(() => {
  if (ws && ws.readyState === WebSocket.OPEN && !document.hidden) ws.send("? state");
}, 500);
window.addEventListener("resize", () => requestAnimationFrame(draw));
document.getElementById("send").addEventListener("submit", (e) => {
  e.preventDefault();
  const text = document.getElementById("records").value;
  if (ws && text.trim()) ws.send(text);
});
document.getElementById("auth").addEventListener("click", () =>
  connect(document.getElementById("secret").value));
// The page's own JavaScript can drive it too: toonface.send("# Mb 80 300").
window.toonface = { send: (text) => ws && ws.send(text), frames: () => frames };
connect("");

// errandbot spatial view: the destination's surface in 3-D (CSS 3D transforms), a tray of the
// options read on site, drag one onto the surface, turn it, send its pose.
//
// Written by hand, no library: the scene is a handful of elements whose transforms come from one
// 4x4 matrix built here (perspective x tilt x orbit), so that a pointer position on the screen is
// turned back into a point on the surface by inverting that same matrix (a plane homography).
// CSS 3D rather than WebGL because it needs no GPU (headless browsers, old phones), text labels
// are plain DOM text, and every part stays inspectable and clickable.
"use strict";

(function () {
  const TAU = Math.PI * 2;
  const deg = (r) => (r * 180) / Math.PI;
  const rad = (d) => (d * Math.PI) / 180;

  function mul(a, b) {
    const out = new Array(16).fill(0);
    for (let r = 0; r < 4; r++)
      for (let c = 0; c < 4; c++)
        for (let k = 0; k < 4; k++) out[r * 4 + c] += a[r * 4 + k] * b[k * 4 + c];
    return out;
  }
  const translate = (x, y, z) => [1, 0, 0, x, 0, 1, 0, y, 0, 0, 1, z, 0, 0, 0, 1];
  const rotX = (a) => [1, 0, 0, 0, 0, Math.cos(a), -Math.sin(a), 0, 0, Math.sin(a), Math.cos(a), 0, 0, 0, 0, 1];
  const rotZ = (a) => [Math.cos(a), -Math.sin(a), 0, 0, Math.sin(a), Math.cos(a), 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
  const perspective = (d) => [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -1 / d, 1];
  // CSS matrix3d() takes the 16 values column by column.
  const css = (m) => "matrix3d(" + [0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15].map((i) => +m[i].toFixed(6)).join(",") + ")";

  function el(tag, cls, text) {
    const node = document.createElement(tag);
    if (cls) node.className = cls;
    if (text !== undefined) node.textContent = text;
    return node;
  }

  class SpatialView {
    // dest: {symbol, name, surface: {width, depth, height}}; options: [{item, description,
    // verified, reason}]; onSend({item, pose}) is called when the person sends the placement.
    constructor(root, dest, options, onSend) {
      this.root = root;
      this.dest = dest;
      this.options = options;
      this.onSend = onSend;
      this.width = +dest.surface.width;
      this.depth = +dest.surface.depth;
      this.height = +dest.surface.height;
      this.tilt = rad(55);
      this.orbit = 0;
      this.placed = null; // {item, x, y, yaw}
      this.build();
      this.layout();
      this.resizeObserver = new ResizeObserver(() => this.layout());
      this.resizeObserver.observe(this.stage);
    }

    build() {
      const r = this.root;
      r.classList.add("spatial");
      r.replaceChildren();
      const head = el("p", "sv-head");
      head.append(el("strong", null, this.dest.name), ` — ${this.width} × ${this.depth} m, ${this.height} m high. `,
        "Drag what you want onto it, turn it, and send.");
      this.stage = el("div", "sv-stage");
      this.stage.setAttribute("role", "application");
      this.stage.setAttribute("aria-label", `3-D view of ${this.dest.name}`);
      this.floor = el("div", "sv-floor");
      this.top = el("div", "sv-top");
      this.top.dataset.frame = this.dest.symbol;
      this.front = el("div", "sv-face sv-front");
      this.sideL = el("div", "sv-face sv-side");
      this.sideR = el("div", "sv-face sv-side");
      this.back = el("div", "sv-face sv-back");
      this.legs = [0, 1, 2, 3].map(() => el("div", "sv-leg"));
      this.you = el("div", "sv-you", "you");
      this.top.append(this.floor, this.back, this.sideL, this.sideR, this.front, ...this.legs, this.you);
      this.stage.append(this.top);

      const controls = el("div", "sv-controls");
      const button = (label, title, fn) => {
        const b = el("button", "sv-btn", label);
        b.type = "button";
        b.title = title;
        b.setAttribute("aria-label", title);
        b.addEventListener("click", fn);
        controls.append(b);
        return b;
      };
      button("◀ view", "turn the view left", () => this.turnView(-30));
      button("view ▶", "turn the view right", () => this.turnView(30));
      this.rotL = button("⟲ 15°", "turn the object left", () => this.turnItem(15));
      this.rotR = button("⟳ 15°", "turn the object right", () => this.turnItem(-15));
      this.readout = el("span", "sv-readout", "nothing placed yet");
      controls.append(this.readout);

      this.tray = el("div", "sv-tray");
      this.tray.setAttribute("aria-label", "options read on site");
      for (const option of this.options) {
        const chip = el("button", "sv-chip");
        chip.type = "button";
        chip.dataset.item = option.item;
        chip.append(el("span", "sv-chip-name", option.item));
        if (option.price) chip.append(el("span", "sv-chip-price", option.price));
        if (option.description) chip.append(el("span", "sv-chip-desc", option.description));
        if (option.verified === false) {
          chip.disabled = true;
          chip.classList.add("unverified");
          chip.append(el("span", "sv-chip-warn", "unverified" + (option.reason ? ": " + option.reason : "")));
        } else {
          chip.addEventListener("pointerdown", (e) => this.startTrayDrag(e, option.item));
          chip.addEventListener("click", (e) => {
            if (this.suppressClick) { this.suppressClick = false; return; }
            e.preventDefault();
            this.place(option.item, 0, 0, this.placed ? this.placed.yaw : 0);
          });
        }
        this.tray.append(chip);
      }
      this.send = el("button", "primary sv-send", "Send");
      this.send.type = "button";
      this.send.disabled = true;
      this.send.addEventListener("click", () => {
        if (!this.placed) return;
        this.send.disabled = true;
        this.onSend({ item: this.placed.item, pose: this.pose() });
      });
      r.append(head, this.stage, controls, this.tray, this.send);

      this.stage.addEventListener("pointerdown", (e) => this.startStageDrag(e));
      this.stage.addEventListener("wheel", (e) => {
        if (!this.placed) return;
        e.preventDefault();
        this.turnItem(e.deltaY > 0 ? -5 : 5);
      }, { passive: false });
      this.pointers = new Map();
    }

    // Pixels per metre and the matrix that maps the surface's local pixels to the stage.
    layout() {
      const rect = this.stage.getBoundingClientRect();
      this.sw = rect.width || 320;
      this.sh = rect.height || 260;
      this.scale = Math.min(this.sw * 0.62 / this.width, this.sh * 0.62 / this.depth);
      this.W = this.width * this.scale;
      this.D = this.depth * this.scale;
      this.H = this.height * this.scale;
      const dist = Math.max(this.sw, this.sh) * 1.6;
      this.matrix = [translate(this.sw / 2, this.sh * 0.42, 0), perspective(dist), rotX(this.tilt),
        rotZ(this.orbit), translate(-this.W / 2, -this.D / 2, 0)].reduce(mul);
      const t = this.top.style;
      t.width = this.W + "px";
      t.height = this.D + "px";
      t.transform = css(this.matrix);
      const th = Math.max(6, 0.04 * this.scale);
      const face = (node, w, h, m) => { node.style.width = w + "px"; node.style.height = h + "px"; node.style.transform = m; };
      face(this.front, this.W, th, `translate3d(0px, ${this.D}px, 0px) rotateX(-90deg)`);
      face(this.back, this.W, th, `translate3d(${this.W}px, 0px, 0px) rotateZ(180deg) rotateX(-90deg)`);
      face(this.sideL, this.D, th, `translate3d(0px, 0px, 0px) rotateZ(90deg) rotateX(-90deg)`);
      face(this.sideR, this.D, th, `translate3d(${this.W}px, ${this.D}px, 0px) rotateZ(-90deg) rotateX(-90deg)`);
      const inset = Math.min(this.W, this.D) * 0.06;
      const corners = [[inset, this.D - inset], [this.W - inset, this.D - inset], [inset, inset], [this.W - inset, inset]];
      this.legs.forEach((leg, i) => face(leg, 6, this.H, `translate3d(${corners[i][0] - 3}px, ${corners[i][1]}px, 0px) rotateX(-90deg)`));
      const margin = this.scale * 0.6;
      face(this.floor, this.W + 2 * margin, this.D + 2 * margin, `translate3d(${-margin}px, ${-margin}px, ${-this.H}px)`);
      this.you.style.transform = `translate3d(${this.W / 2}px, ${this.D + this.scale * 0.3}px, ${-this.H + 2}px) translate(-50%, -50%)`;
      this.drawItem();
    }

    // Stage pixels -> surface pixels (u right, v down the element) by inverting the homography.
    unproject(sx, sy) {
      const m = this.matrix;
      const a = m[0] - sx * m[12], b = m[1] - sx * m[13], c = sx * m[15] - m[3];
      const d = m[4] - sy * m[12], e = m[5] - sy * m[13], f = sy * m[15] - m[7];
      const det = a * e - b * d;
      if (Math.abs(det) < 1e-9) return null;
      return { u: (c * e - b * f) / det, v: (a * f - c * d) / det };
    }

    // Surface pixels -> stage pixels.
    project(u, v) {
      const m = this.matrix;
      const w = m[12] * u + m[13] * v + m[15];
      return { x: (m[0] * u + m[1] * v + m[3]) / w, y: (m[4] * u + m[5] * v + m[7]) / w };
    }

    // Where a client (viewport) point falls on the surface, in metres, or null if off it.
    surfacePoint(clientX, clientY) {
      const rect = this.stage.getBoundingClientRect();
      const p = this.unproject(clientX - rect.left, clientY - rect.top);
      if (!p) return null;
      const x = p.u / this.scale - this.width / 2;
      const y = this.depth / 2 - p.v / this.scale;
      const on = Math.abs(x) <= this.width / 2 && Math.abs(y) <= this.depth / 2;
      return { x, y, on };
    }

    // The viewport point of a surface point given in metres (for tests and the readout).
    screenPoint(x, y) {
      const rect = this.stage.getBoundingClientRect();
      const p = this.project((x + this.width / 2) * this.scale, (this.depth / 2 - y) * this.scale);
      return { x: rect.left + p.x, y: rect.top + p.y };
    }

    clamp(x, y) {
      const hw = this.width / 2 - 0.02, hd = this.depth / 2 - 0.02;
      return { x: Math.max(-hw, Math.min(hw, x)), y: Math.max(-hd, Math.min(hd, y)) };
    }

    place(item, x, y, yaw) {
      const c = this.clamp(x, y);
      this.placed = { item, x: c.x, y: c.y, yaw: ((yaw + 540) % 360) - 180 };
      for (const chip of this.tray.querySelectorAll(".sv-chip"))
        chip.classList.toggle("chosen", chip.dataset.item === item);
      this.send.disabled = false;
      this.send.textContent = `Send ${item} to ${this.dest.name}`;
      this.drawItem();
    }

    unplace() {
      this.placed = null;
      for (const chip of this.tray.querySelectorAll(".sv-chip")) chip.classList.remove("chosen");
      this.send.disabled = true;
      this.send.textContent = "Send";
      this.drawItem();
    }

    drawItem() {
      if (!this.token) {
        this.token = el("div", "sv-item");
        this.token.append(el("div", "sv-foot"), el("div", "sv-can"), el("div", "sv-label"));
        this.top.append(this.token);
      }
      if (!this.placed) {
        this.token.hidden = true;
        this.readout.textContent = "nothing placed yet";
        return;
      }
      const p = this.placed;
      const u = (p.x + this.width / 2) * this.scale, v = (this.depth / 2 - p.y) * this.scale;
      const size = Math.max(28, 0.09 * this.scale);
      this.token.hidden = false;
      this.token.dataset.item = p.item;
      this.token.style.transform = `translate3d(${u}px, ${v}px, 1px) rotateZ(${-p.yaw}deg)`;
      const [foot, can, label] = this.token.children;
      foot.style.width = foot.style.height = size + "px";
      foot.style.transform = `translate(-50%, -50%)`;
      const canW = size * 0.55, canH = size * 1.1;
      can.style.width = canW + "px";
      can.style.height = canH + "px";
      can.style.transform = `translate(-50%, 0) rotateX(-90deg) translateY(-100%)`;
      label.textContent = p.item;
      label.title = p.item;
      label.style.transform = `translate(-50%, 0) rotateX(-90deg) translateY(-100%) translateY(${-canH - 4}px) rotateY(${deg(this.orbit) - p.yaw}deg)`;
      this.readout.textContent = `${p.item}: x ${p.x.toFixed(2)} m, y ${p.y.toFixed(2)} m, turned ${p.yaw.toFixed(0)}°`;
    }

    pose() {
      const p = this.placed;
      return { frame: this.dest.symbol, x: +p.x.toFixed(4), y: +p.y.toFixed(4), z: this.height, yaw: +p.yaw.toFixed(2) };
    }

    turnView(d) {
      this.orbit = (this.orbit + rad(d)) % TAU;
      this.layout();
    }

    turnItem(d) {
      if (!this.placed) return;
      this.place(this.placed.item, this.placed.x, this.placed.y, this.placed.yaw + d);
    }

    // A chip dragged from the tray: a ghost follows the pointer until it is over the surface.
    startTrayDrag(e, item) {
      if (e.button !== undefined && e.button > 0) return;
      const chip = e.currentTarget;
      const startX = e.clientX, startY = e.clientY;
      let ghost = null, moved = false;
      chip.setPointerCapture(e.pointerId);
      const move = (ev) => {
        if (!moved && Math.hypot(ev.clientX - startX, ev.clientY - startY) < 6) return;
        if (!moved) {
          moved = true;
          ghost = el("div", "sv-ghost", item);
          document.body.append(ghost);
        }
        ghost.style.left = ev.clientX + "px";
        ghost.style.top = ev.clientY + "px";
        const at = this.surfacePoint(ev.clientX, ev.clientY);
        ghost.classList.toggle("over", !!(at && at.on));
        if (at && at.on) this.place(item, at.x, at.y, this.placed ? this.placed.yaw : 0);
      };
      const up = (ev) => {
        chip.removeEventListener("pointermove", move);
        chip.removeEventListener("pointerup", up);
        chip.removeEventListener("pointercancel", up);
        if (ghost) ghost.remove();
        if (!moved) return; // a tap: the click handler places it in the middle
        this.suppressClick = true;
        const at = this.surfacePoint(ev.clientX, ev.clientY);
        if (at && at.on) this.place(item, at.x, at.y, this.placed ? this.placed.yaw : 0);
        else if (this.placed && this.placed.item === item && !(at && at.on)) this.unplace();
      };
      chip.addEventListener("pointermove", move);
      chip.addEventListener("pointerup", up);
      chip.addEventListener("pointercancel", up);
    }

    // On the stage: one pointer on the object moves it, elsewhere turns and tilts the view; two
    // pointers twist the object.
    startStageDrag(e) {
      e.preventDefault();
      this.stage.setPointerCapture(e.pointerId);
      this.pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
      const onItem = this.placed && this.token && this.token.contains(e.target);
      const at = this.surfacePoint(e.clientX, e.clientY);
      const grab = onItem || (this.placed && at && at.on && Math.hypot(at.x - this.placed.x, at.y - this.placed.y) < 0.08);
      let last = { x: e.clientX, y: e.clientY };
      const angle = () => {
        const [a, b] = [...this.pointers.values()];
        return Math.atan2(b.y - a.y, b.x - a.x);
      };
      let twist = this.pointers.size === 2 ? angle() : null;
      const move = (ev) => {
        if (!this.pointers.has(ev.pointerId)) return;
        this.pointers.set(ev.pointerId, { x: ev.clientX, y: ev.clientY });
        if (this.pointers.size >= 2 && this.placed) {
          const now = angle();
          if (twist !== null) this.turnItem(-deg(now - twist));
          twist = now;
          return;
        }
        if (grab && this.placed) {
          const p = this.surfacePoint(ev.clientX, ev.clientY);
          if (p) this.place(this.placed.item, p.x, p.y, this.placed.yaw);
        } else {
          this.orbit = (this.orbit + (ev.clientX - last.x) * 0.01) % TAU;
          this.tilt = Math.max(rad(20), Math.min(rad(80), this.tilt - (ev.clientY - last.y) * 0.006));
          this.layout();
        }
        last = { x: ev.clientX, y: ev.clientY };
      };
      const up = (ev) => {
        this.pointers.delete(ev.pointerId);
        if (this.pointers.size < 2) twist = null;
        if (this.pointers.size === 0) {
          this.stage.removeEventListener("pointermove", move);
          this.stage.removeEventListener("pointerup", up);
          this.stage.removeEventListener("pointercancel", up);
        }
      };
      if (this.pointers.size === 1) {
        this.stage.addEventListener("pointermove", move);
        this.stage.addEventListener("pointerup", up);
        this.stage.addEventListener("pointercancel", up);
      }
    }

    destroy() {
      this.resizeObserver.disconnect();
    }
  }

  window.SpatialView = SpatialView;
})();

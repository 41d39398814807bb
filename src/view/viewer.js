// relay view: plays a plan on one clock. Every pose comes from the data Relay wrote into the
// page (#plan-data, see src/view/mod.rs); this script only draws them. `#t=T` in the address
// shows the frame at T seconds, paused, and `size=WxH` fixes the picture's size in pixels (what
// `relay view --png` screenshots: `#t=T&size=WxH`).
"use strict";
(function () {
  const data = JSON.parse(document.getElementById("plan-data").textContent);
  const params = new URLSearchParams(location.hash.slice(1));
  const fixedSize = /^(\d+)x(\d+)$/.exec(params.get("size") || "");
  const width = () => fixedSize ? Number(fixedSize[1]) : window.innerWidth;
  const height = () => fixedSize ? Number(fixedSize[2]) : window.innerHeight;
  if (fixedSize) {
    // The page is this size whatever the window's (the panel's place included).
    document.body.style.width = width() + "px";
    document.body.style.height = height() + "px";
  }
  THREE.Object3D.DefaultUp.set(0, 0, 1);

  const view = document.getElementById("view");
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(width(), height());
  view.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f5f7);
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  const sun = new THREE.DirectionalLight(0xffffff, 0.6);
  sun.position.set(2, -3, 5);
  scene.add(sun);

  function setPose(obj, p) {
    obj.position.set(p[0], p[1], p[2]);
    obj.quaternion.set(p[3], p[4], p[5], p[6]);
  }

  // One shape of the data as a three.js object (cylinders run along y in both).
  function shapeObject(s, material) {
    switch (s.kind) {
      case "box":
        return new THREE.Mesh(new THREE.BoxBufferGeometry(s.size[0], s.size[1], s.size[2]), material);
      case "sphere":
        return new THREE.Mesh(new THREE.SphereBufferGeometry(s.radius, 24, 16), material);
      case "cylinder":
        return new THREE.Mesh(new THREE.CylinderBufferGeometry(s.radius, s.radius, s.length, 24), material);
      case "capsule": {
        const a = new THREE.Vector3().fromArray(s.a), b = new THREE.Vector3().fromArray(s.b);
        const group = new THREE.Group();
        const axis = b.clone().sub(a);
        const tube = new THREE.Mesh(
          new THREE.CylinderBufferGeometry(s.radius, s.radius, axis.length(), 24), material);
        tube.position.copy(a.clone().add(b).multiplyScalar(0.5));
        if (axis.length() > 0) {
          tube.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), axis.clone().normalize());
        }
        group.add(tube);
        for (const end of [a, b]) {
          const cap = new THREE.Mesh(new THREE.SphereBufferGeometry(s.radius, 24, 12), material);
          cap.position.copy(end);
          group.add(cap);
        }
        return group;
      }
      case "mesh": {
        const g = new THREE.BufferGeometry();
        g.setAttribute("position", new THREE.Float32BufferAttribute(s.vertices, 3));
        g.setIndex(s.triangles);
        g.computeVertexNormals();
        return new THREE.Mesh(g, material);
      }
      default:
        throw new Error("unknown shape kind " + s.kind);
    }
  }

  const material = (colour, opacity) => new THREE.MeshLambertMaterial({
    color: colour, transparent: opacity < 1, opacity: opacity, side: THREE.DoubleSide,
  });
  const armMaterials = data.arms.map((a) => material(a.colour, 1));
  const obstacleMaterial = material(0xa8adb4, 0.75);
  const objectMaterial = material(0xe8a317, 1);

  // Bodies: a group per body, posed every frame if it moves.
  const counts = { link: 0, obstacle: 0, object: 0 };
  const tracked = [];
  const armBodies = data.arms.map(() => []);
  const objectBodies = [];
  // Bodies shown from a frame on (obstacles that scripted events add): [group, first frame].
  const appearing = [];
  for (const b of data.bodies) {
    const m = b.kind === "link" ? armMaterials[b.arm]
      : b.kind === "object" ? objectMaterial : obstacleMaterial;
    const group = new THREE.Group();
    group.name = b.name;
    group.userData.body = b.kind;
    for (const s of b.shapes) {
      const o = shapeObject(s.shape, m);
      setPose(o, s.pose);
      group.add(o);
    }
    if (b.pose) setPose(group, b.pose);
    if (b.track !== null) tracked[b.track] = group;
    if (b.shown_from !== null) appearing.push([group, b.shown_from]);
    if (b.kind === "link") armBodies[b.arm].push(group);
    if (b.kind === "object") objectBodies.push(group);
    counts[b.kind] += 1;
    scene.add(group);
  }

  // Tool paths, meet points (in the taker's colour) and a floor grid.
  data.arms.forEach((a) => {
    const g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.Float32BufferAttribute(a.tool_path, 3));
    scene.add(new THREE.Line(g, new THREE.LineBasicMaterial({ color: a.colour })));
  });
  for (const mp of data.meet_points) {
    const marker = new THREE.Mesh(new THREE.OctahedronBufferGeometry(0.03),
      new THREE.MeshBasicMaterial({ color: data.arms[mp.to].colour, wireframe: true }));
    setPose(marker, mp.pose);
    scene.add(marker);
  }
  const bounds = new THREE.Box3();
  for (const o of scene.children) if (o.userData.body) bounds.expandByObject(o);
  data.arms.forEach((a) => {
    for (let i = 0; i < a.tool_path.length; i += 3) {
      bounds.expandByPoint(new THREE.Vector3().fromArray(a.tool_path, i));
    }
  });
  const centre = bounds.getCenter(new THREE.Vector3());
  const size = Math.max(bounds.getSize(new THREE.Vector3()).length(), 0.5);
  const grid = new THREE.GridHelper(Math.ceil(size * 2), Math.ceil(size * 2) * 4, 0xc0c4ca, 0xdde0e4);
  grid.rotation.x = Math.PI / 2;
  grid.position.set(centre.x, centre.y, Math.min(bounds.min.z, 0));
  scene.add(grid);

  const camera = new THREE.PerspectiveCamera(40, width() / height(), 0.01, 100);
  camera.position.copy(centre).add(new THREE.Vector3(0.8, -1.2, 1.3).normalize().multiplyScalar(size * 1.1));
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.update();

  // The clock and the controls.
  const el = (id) => document.getElementById(id);
  const slider = el("time"), play = el("play"), speed = el("speed");
  slider.max = data.frames - 1;
  const rows = data.arms.map((a) => {
    const row = document.createElement("div");
    row.innerHTML = '<span class="swatch"></span><b></b> <span class="task"></span>';
    row.querySelector(".swatch").style.background = a.colour;
    row.querySelector("b").textContent = a.id;
    el("arms").appendChild(row);
    return row.querySelector(".task");
  });
  let t = 0, playing = false, last = null;

  const frameAt = (time) => time >= data.makespan ? data.frames - 1
    : Math.max(0, Math.min(data.frames - 1, Math.round(time * data.rate)));

  function taskOf(arm, time) {
    let now = null;
    for (const m of data.motions) {
      if (m.arm === arm && m.start <= time && time <= m.end) now = m;
    }
    if (now) return now.kind + (now.object ? " " + now.object : "") + " (task " + now.task + ")";
    const held = data.holds.filter((h) => h.arm === arm && h.from <= time && time < h.to);
    const next = data.motions.find((m) => m.arm === arm && m.start > time);
    return (next ? "waiting" : "done")
      + (held.length ? ", holding " + held.map((h) => h.object).join(", ") : "")
      + (next ? ", then " + next.kind : "");
  }

  function show(time) {
    t = Math.max(0, Math.min(data.makespan, time));
    const frame = frameAt(t);
    for (let k = 0; k < data.tracks; k++) {
      const i = (frame * data.tracks + k) * 7;
      setPose(tracked[k], data.poses.slice(i, i + 7));
    }
    for (const [group, from] of appearing) group.visible = frame >= from;
    slider.value = frame;
    el("clock").textContent = "t = " + t.toFixed(2) + " / " + data.makespan.toFixed(2) + " s";
    rows.forEach((r, arm) => { r.textContent = taskOf(arm, t); });
    renderer.render(scene, camera);
    report(frame);
  }

  // Screen box [x0, y0, x1, y1] (CSS pixels) of some bodies, or null.
  function screenBox(groups) {
    const box = new THREE.Box3();
    for (const g of groups) box.expandByObject(g);
    if (box.isEmpty()) return null;
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    for (let c = 0; c < 8; c++) {
      const p = new THREE.Vector3(c & 1 ? box.max.x : box.min.x, c & 2 ? box.max.y : box.min.y,
        c & 4 ? box.max.z : box.min.z).project(camera);
      const x = (p.x + 1) / 2 * width(), y = (1 - p.y) / 2 * height();
      x0 = Math.min(x0, x); y0 = Math.min(y0, y); x1 = Math.max(x1, x); y1 = Math.max(y1, y);
    }
    return [x0, y0, x1, y1].map(Math.round);
  }

  // What tests read (`chromium --dump-dom`): counts of what was built, the frame shown, the
  // bodies hidden in it, where each arm and the objects are on screen, and the panel's box.
  function report(frame) {
    const panel = el("panel").getBoundingClientRect();
    el("status").textContent = JSON.stringify({
      ready: true, t: t, frame: frame, frames: data.frames, bodies: counts,
      hidden: appearing.filter(([g]) => !g.visible).map(([g]) => g.name),
      arms: data.arms.map((a, i) => ({ id: a.id, task: taskOf(i, t), box: screenBox(armBodies[i]) })),
      objects: screenBox(objectBodies),
      panel: [panel.left, panel.top, panel.right, panel.bottom].map(Math.ceil),
      size: [width(), height()],
    });
  }

  function tick(now) {
    if (playing && last !== null) {
      show(t + (now - last) / 1000 * Number(speed.value));
      if (t >= data.makespan) setPlaying(false);
    } else {
      renderer.render(scene, camera);
    }
    last = now;
    requestAnimationFrame(tick);
  }
  function setPlaying(on) {
    playing = on;
    play.textContent = on ? "pause" : "play";
  }
  play.onclick = () => {
    if (!playing && t >= data.makespan) show(0);
    setPlaying(!playing);
  };
  slider.oninput = () => { setPlaying(false); show(Number(slider.value) / data.rate); };
  window.onresize = () => {
    camera.aspect = width() / height();
    camera.updateProjectionMatrix();
    renderer.setSize(width(), height());
    show(t);
  };

  const fixed = params.has("t");
  show(fixed ? Number(params.get("t")) : 0);
  setPlaying(!fixed);
  requestAnimationFrame(tick);
})();

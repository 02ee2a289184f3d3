// The 3-D room in the world frame (three.js): sensors as frusta from the rig, the table, the robot
// head, skeletons with their ids, faces with head and eye gaze rays, objects with track ids and
// the sound direction. update(scene) rebuilds the dynamic part from one /rigsense/preview/scene
// message and returns what it holds (the page's state, which the browser test checks).
import * as THREE from "three";
import {OrbitControls} from "three/addons/controls/OrbitControls.js";
import {CSS2DObject, CSS2DRenderer} from "three/addons/renderers/CSS2DRenderer.js";
import {BONES, personColour} from "./view.js";

const FRUSTUM_DEPTH_M = 0.25;
const TABLE_M = [1.0, 0.7];  // the patch of the table plane drawn: across, then along its second axis

const v3 = (p) => new THREE.Vector3(p[0], p[1], p[2]);

function label(text, colour = "#fff") {
  const el = document.createElement("div");
  el.className = "tag";
  el.textContent = text;
  el.style.color = colour;
  return new CSS2DObject(el);
}

function segments(points, colour) {
  const geometry = new THREE.BufferGeometry().setFromPoints(points);
  return new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({color: colour}));
}

/// The sensor's view pyramid: its optical centre and the four image corners FRUSTUM_DEPTH_M ahead.
function frustum(sensor) {
  const K = sensor.intrinsics, R = sensor.world_from_sensor.R, t = sensor.world_from_sensor.t;
  const toWorld = (c) => new THREE.Vector3(
      R[0][0] * c[0] + R[0][1] * c[1] + R[0][2] * c[2] + t[0],
      R[1][0] * c[0] + R[1][1] * c[1] + R[1][2] * c[2] + t[1],
      R[2][0] * c[0] + R[2][1] * c[1] + R[2][2] * c[2] + t[2]);
  const d = FRUSTUM_DEPTH_M;
  const corner = (u, v) => toWorld([(u - K.cx) / K.fx * d, (v - K.cy) / K.fy * d, d]);
  const o = toWorld([0, 0, 0]);
  const c = [corner(0, 0), corner(K.width, 0), corner(K.width, K.height), corner(0, K.height)];
  const points = [];
  for (let i = 0; i < 4; i++) points.push(o, c[i], c[i], c[(i + 1) % 4]);
  points.push(c[0], toWorld([0, (-K.cy / K.fy) * d * 1.2, d]));  // a tick on the image's top edge: which way is up
  const colour = sensor.kind === "camera" ? 0x66aaff : 0xffaa44;
  const group = new THREE.Group();
  group.add(segments(points, colour));
  const tag = label(sensor.id, sensor.kind === "camera" ? "#9cf" : "#fc8");
  tag.position.copy(o);
  group.add(tag);
  return group;
}

export class Room {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    container.appendChild(this.renderer.domElement);
    this.labels = new CSS2DRenderer();
    this.labels.domElement.style.position = "absolute";
    this.labels.domElement.style.top = "0";
    this.labels.domElement.style.pointerEvents = "none";
    container.appendChild(this.labels.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x15171b);
    this.camera = new THREE.PerspectiveCamera(55, 1, 0.05, 50);
    // behind and above the front Kinect (the world origin of report 001's rig), looking into the room
    this.camera.position.set(0.9, 1.1, -1.0);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0, -0.1, 0.9);
    this.controls.update();
    this.scene.add(new THREE.AxesHelper(0.2));
    const grid = new THREE.GridHelper(4, 16, 0x333a44, 0x262b33);
    grid.position.y = -0.8;  // a floor hint; rooms differ, so it only gives a sense of scale
    this.scene.add(grid);
    this.rigGroup = new THREE.Group();
    this.dynamic = new THREE.Group();
    this.scene.add(this.rigGroup, this.dynamic);
    this.rigKey = "";
    this.rendered = 0;
    this.summary = {};
    // Drawn on demand (a new scene, a turn of the view, a resize), not every animation frame: a
    // page left open, or a headless browser on SwiftShader, does not spend a core redrawing.
    this.pending = false;
    this.controls.addEventListener("change", () => this.requestRender());
    this.resize();
    window.addEventListener("resize", () => this.resize());
  }

  requestRender() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      this.renderer.render(this.scene, this.camera);
      this.labels.render(this.scene, this.camera);
      this.rendered++;
    });
  }

  resize() {
    const w = this.container.clientWidth || 400, h = this.container.clientHeight || 560;
    this.renderer.setSize(w, h);
    this.labels.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  clear(group) {
    for (const child of [...group.children]) {
      child.traverse((o) => {
        if (o.geometry) o.geometry.dispose();
        if (o.material) o.material.dispose();
        if (o.element) o.element.remove();  // CSS2DObject's label
      });
      group.remove(child);
    }
  }

  update(scene) {
    const rigKey = JSON.stringify(scene.rig.sensors.map((s) => [s.id, s.world_from_sensor, s.intrinsics]));
    if (rigKey !== this.rigKey) {
      this.clear(this.rigGroup);
      for (const s of scene.rig.sensors) this.rigGroup.add(frustum(s));
      this.rigKey = rigKey;
    }
    this.clear(this.dynamic);
    const d = this.dynamic;
    const people = [];
    let bones = 0;
    for (const person of scene.people || []) {
      const colour = personColour(person.id);
      const points = [];
      for (const [a, b] of BONES) {
        if (person.joints[a] && person.joints[b]) points.push(v3(person.joints[a]), v3(person.joints[b]));
      }
      bones += points.length / 2;
      if (points.length) d.add(segments(points, colour));
      const joints = person.joints.filter((j) => j);
      for (const j of joints) {
        const ball = new THREE.Mesh(new THREE.SphereGeometry(0.018, 8, 6), new THREE.MeshBasicMaterial({color: colour}));
        ball.position.copy(v3(j));
        d.add(ball);
      }
      const head = person.joints[1] || joints[0];
      if (head) {
        const tag = label(`${person.is_child ? "child " : ""}${person.id}`, colour);
        tag.position.copy(v3(head)).add(new THREE.Vector3(0, 0.15, 0));
        d.add(tag);
      }
      people.push({id: person.id, is_child: person.is_child, joints: joints.length});
    }
    for (const f of scene.faces || []) {
      const face = new THREE.Mesh(new THREE.SphereGeometry(0.06, 12, 8),
                                  new THREE.MeshBasicMaterial({color: 0xffcc33, wireframe: true}));
      face.position.copy(v3(f));
      d.add(face);
    }
    let rays = 0;
    for (const [ray, colour, length] of [[scene.head_gaze, 0xffcc33, 0.8], [scene.eye_gaze, 0x33ffff, 1.2]]) {
      if (!ray || !ray.origin || !ray.direction) continue;
      const o = v3(ray.origin), e = o.clone().add(v3(ray.direction).multiplyScalar(length));
      d.add(segments([o, e], colour));
      rays++;
    }
    if (scene.table) {
      // V19 is three points on the table top, not its outline: draw a TABLE_M patch of that plane
      // around the toys (or the first point), which is where the table is known to be.
      const [p0, p1, p2] = scene.table.map(v3);
      const u = p1.clone().sub(p0).normalize();
      const n = u.clone().cross(p2.clone().sub(p0)).normalize();
      const w = n.clone().cross(u);
      const toys = (scene.objects || []).filter((o) => o.position).map((o) => v3(o.position));
      const centre = toys.length ? toys.reduce((a, b) => a.add(b), new THREE.Vector3()).divideScalar(toys.length) : p0.clone();
      centre.sub(n.clone().multiplyScalar(centre.clone().sub(p0).dot(n)));  // onto the plane
      const corner = (a, b) => centre.clone().add(u.clone().multiplyScalar(a * TABLE_M[0] / 2)).add(w.clone().multiplyScalar(b * TABLE_M[1] / 2));
      const c = [corner(-1, -1), corner(1, -1), corner(1, 1), corner(-1, 1)];
      const geometry = new THREE.BufferGeometry().setFromPoints([c[0], c[1], c[2], c[0], c[2], c[3]]);
      d.add(new THREE.Mesh(geometry, new THREE.MeshBasicMaterial(
          {color: 0x8b6b4a, side: THREE.DoubleSide, transparent: true, opacity: 0.45})));
      d.add(segments([c[0], c[1], c[1], c[2], c[2], c[3], c[3], c[0]], 0xc09060));
      const tag = label("table", "#c96");
      tag.position.copy(c[3]);
      d.add(tag);
    }
    if (scene.robot_head) {
      const robot = new THREE.Mesh(new THREE.SphereGeometry(0.07, 16, 12), new THREE.MeshBasicMaterial({color: 0xcccccc, wireframe: true}));
      robot.position.copy(v3(scene.robot_head));
      d.add(robot);
      const tag = label("robot", "#ddd");
      tag.position.copy(robot.position).add(new THREE.Vector3(0, 0.11, 0));
      d.add(tag);
    }
    const objects = [];
    for (const o of scene.objects || []) {
      if (!o.position) continue;
      const box = new THREE.Mesh(new THREE.BoxGeometry(0.05, 0.05, 0.05), new THREE.MeshBasicMaterial({color: 0xff4444}));
      box.position.copy(v3(o.position));
      d.add(box);
      const tag = label(`#${o.id}`, "#f88");
      tag.position.copy(box.position).add(new THREE.Vector3(0, 0.07, 0));
      d.add(tag);
      objects.push(o.id);
    }
    let sound = false;
    if (scene.sound) {
      // from the front Kinect (the rig's first kinect, else the world origin): horizontal towards
      // the child's right (+x), vertical up (+y), 0/0 straight into the room (+z)
      const front = scene.rig.sensors.find((s) => s.kind.startsWith("kinect"));
      const o = front ? v3(front.world_from_sensor.t) : new THREE.Vector3();
      const h = scene.sound.horizontal_deg * Math.PI / 180, v = scene.sound.vertical_deg * Math.PI / 180;
      const dir = new THREE.Vector3(Math.sin(h) * Math.cos(v), Math.sin(v), Math.cos(h) * Math.cos(v));
      d.add(new THREE.ArrowHelper(dir, o, 1.0, 0x66ff66, 0.12, 0.06));
      const tag = label(`sound ${scene.sound.horizontal_deg.toFixed(0)}°`, "#8f8");
      tag.position.copy(o.clone().add(dir.clone().multiplyScalar(1.05)));
      d.add(tag);
      sound = true;
    }
    this.requestRender();
    const gl = this.renderer.getContext();
    this.summary = {
      webgl: !!gl && !gl.isContextLost(),
      renderer: gl ? String(gl.getParameter(gl.VERSION)) : null,
      sensors: scene.rig.sensors.length,
      frusta: this.rigGroup.children.length,
      people,
      bones,
      faces: (scene.faces || []).length,
      gaze_rays: rays,
      objects,
      table: !!scene.table,
      robot_head: !!scene.robot_head,
      sound,
      rendered: this.rendered,
    };
    return this.summary;
  }
}

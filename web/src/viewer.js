// The 3D view: a part's cells as meshes, orbit controls, and picking surfaces by clicking faces.
// An edit's part before or after is shown in place of the part (and cannot be picked from).
//
// The server sends each cell as triangles with, for each triangle, the index of the surface of the
// script it lies on (see csgpt/serve/mesh.py). The parts count in mm with z up; so does the scene.

import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { decode } from "./api.js";

const NO_SURFACE = 0xffff;
const PICK_COLOR = new THREE.Color("#f5b800");
const PICK_UNDER_COMPLETION = new THREE.Color("#d8c98e"); // picks, paler while a completion is shown
const HOVER_COLOR = new THREE.Color("#ffe27a");
const EDGE_COLOR = 0x2a3138;
const CLICK_SLOP = 5; // pixels a pointer may move between down and up and still be a click

function srgb(rgb) {
  return new THREE.Color().setRGB(rgb[0], rgb[1], rgb[2], THREE.SRGBColorSpace);
}

export class Viewer {
  /**
   * @param {HTMLCanvasElement} canvas
   * @param {{onPick: (name: string) => void, onHover: (name: string|null, x: number, y: number) => void}} handlers
   */
  constructor(canvas, { onPick, onHover }) {
    this.canvas = canvas;
    this.onPick = onPick;
    this.onHover = onHover;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, alpha: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    this.renderer.setClearColor(0x000000, 0); // the page's background shows through
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(35, 1, 0.1, 10000);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.enableDamping = false;
    this.controls.addEventListener("change", () => this.render());
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8f96, 1.6));
    this.light = new THREE.DirectionalLight(0xffffff, 1.6);
    this.camera.add(this.light);
    this.light.position.set(0.4, 0.8, 1);
    this.scene.add(this.camera);
    this.raycaster = new THREE.Raycaster();
    this.input = new THREE.Group(); // cells of the input: grey, pickable
    this.output = new THREE.Group(); // cells of a completion: in colour
    this.part = new THREE.Group(); // the open part and its completion
    this.part.add(this.input, this.output);
    this.edited = new THREE.Group(); // an edit's part, before or after, shown instead of the part
    this.scene.add(this.part, this.edited);
    this.surfaces = []; // the surface table of the part: [{name, kind, label, shown}]
    this.picked = new Set();
    this.hovered = null;
    this.down = null;
    canvas.addEventListener("pointerdown", (e) => this.pointerDown(e));
    canvas.addEventListener("pointerup", (e) => this.pointerUp(e));
    canvas.addEventListener("pointermove", (e) => this.pointerMove(e));
    canvas.addEventListener("pointerleave", () => this.setHovered(null, 0, 0));
    new ResizeObserver(() => this.resize()).observe(canvas);
    this.resize();
  }

  resize() {
    const { clientWidth: w, clientHeight: h } = this.canvas;
    if (w === 0 || h === 0) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }

  /** Build the meshes of one cell of the server's payload. */
  cellObject(cell) {
    const positions = decode(cell.positions, Float32Array);
    const normals = decode(cell.normals, Float32Array);
    const indices = decode(cell.indices, Uint32Array);
    const faceSurfaces = decode(cell.surfaces, Uint16Array);
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(positions, 3));
    geometry.setAttribute("normal", new THREE.BufferAttribute(normals, 3));
    geometry.setIndex(new THREE.BufferAttribute(indices, 1));
    // Faces of the solid do not share vertices, so each vertex lies on its triangles' surface.
    const vertexSurfaces = new Uint16Array(positions.length / 3).fill(NO_SURFACE);
    for (let t = 0; t < faceSurfaces.length; t++) {
      for (let k = 0; k < 3; k++) vertexSurfaces[indices[3 * t + k]] = faceSurfaces[t];
    }
    const base = srgb(cell.color);
    const colors = new Float32Array(positions.length);
    for (let i = 0; i < colors.length; i += 3) base.toArray(colors, i);
    geometry.setAttribute("color", new THREE.BufferAttribute(colors, 3));
    geometry.computeBoundingSphere();
    const material = new THREE.MeshStandardMaterial({
      vertexColors: true,
      roughness: 0.75,
      metalness: 0.0,
      polygonOffset: true,
      polygonOffsetFactor: cell.role === "output" ? 0 : 1,
      polygonOffsetUnits: 1,
    });
    const mesh = new THREE.Mesh(geometry, material);
    mesh.userData = { cell: cell.name, role: cell.role, base, faceSurfaces, vertexSurfaces };
    const edges = new THREE.LineSegments(
      new THREE.EdgesGeometry(geometry, 25),
      new THREE.LineBasicMaterial({ color: EDGE_COLOR, transparent: true, opacity: 0.55 }),
    );
    edges.raycast = () => {};
    mesh.add(edges);
    return mesh;
  }

  clearGroup(group) {
    for (const child of [...group.children]) {
      child.traverse((o) => {
        if (o.geometry) o.geometry.dispose();
        if (o.material) o.material.dispose();
      });
      group.remove(child);
    }
  }

  /** Show a part (the server's mesh payload); frames it when `frame` is true. */
  showPart(mesh, { frame = true } = {}) {
    this.clearGroup(this.input);
    this.clearGroup(this.output);
    this.surfaces = mesh.surfaces;
    this.picked = new Set();
    this.hovered = null;
    for (const cell of mesh.cells) if (cell.role === "input") this.input.add(this.cellObject(cell));
    if (frame) this.frame(mesh.box);
    this.recolor();
  }

  /** Show a completion's output cells over the input, framed with it from where the camera looks. */
  showCompletion(mesh) {
    this.clearGroup(this.output);
    for (const cell of mesh.cells) if (cell.role === "output") this.output.add(this.cellObject(cell));
    this.frame(mesh.box, { keepDirection: true });
    this.recolor();
  }

  clearCompletion() {
    this.clearGroup(this.output);
    this.recolor();
  }

  setCompletionVisible(visible) {
    this.output.visible = visible;
    this.recolor();
  }

  /**
   * Show an edit's part (a mesh payload: kept cells grey, added ones in colour) instead of the open
   * part; frames `box` ([lo, hi]) from where the camera looks, when given.
   */
  showEdit(mesh, box = null) {
    this.clearGroup(this.edited);
    for (const cell of mesh.cells) this.edited.add(this.cellObject(cell));
    this.part.visible = false;
    this.setHovered(null, 0, 0);
    if (box) this.frame(box, { keepDirection: true });
    this.render();
  }

  /** Back to the open part. */
  clearEdit() {
    this.clearGroup(this.edited);
    this.part.visible = true;
    this.render();
  }

  /** Frame a box ([lo, hi] in mm): from the default direction, or from where the camera looks now. */
  frame(box, { keepDirection = false } = {}) {
    const lo = new THREE.Vector3(...box[0]);
    const hi = new THREE.Vector3(...box[1]);
    const centre = lo.clone().add(hi).multiplyScalar(0.5);
    const radius = Math.max(hi.clone().sub(lo).length() / 2, 1e-3);
    const distance = (radius / Math.sin(THREE.MathUtils.degToRad(this.camera.fov / 2))) * 1.15;
    const direction = keepDirection
      ? this.camera.position.clone().sub(this.controls.target).normalize()
      : new THREE.Vector3(-0.55, -0.85, 0.62).normalize();
    this.camera.position.copy(centre).addScaledVector(direction, distance);
    this.camera.near = distance / 100;
    this.camera.far = distance * 100;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(centre);
    this.controls.update();
    this.render();
  }

  surfaceIndex(name) {
    return this.surfaces.findIndex((s) => s.name === name);
  }

  setPicked(names) {
    this.picked = new Set(names.map((n) => this.surfaceIndex(n)).filter((i) => i >= 0));
    this.recolor();
  }

  /** Paint picked surfaces (and the one under the pointer) over the cells' own colour. */
  recolor() {
    const completed = this.output.visible && this.output.children.length > 0;
    const pickColor = completed ? PICK_UNDER_COMPLETION : PICK_COLOR;
    for (const mesh of this.input.children) {
      const { base, vertexSurfaces } = mesh.userData;
      const colors = mesh.geometry.getAttribute("color");
      for (let v = 0; v < vertexSurfaces.length; v++) {
        const s = vertexSurfaces[v];
        const color = this.picked.has(s) ? pickColor : s === this.hovered ? HOVER_COLOR : base;
        color.toArray(colors.array, 3 * v);
      }
      colors.needsUpdate = true;
    }
    this.render();
  }

  /** The first face under a point of the canvas (client coordinates), or null. */
  hit(clientX, clientY) {
    const rect = this.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(
      ((clientX - rect.left) / rect.width) * 2 - 1,
      -((clientY - rect.top) / rect.height) * 2 + 1,
    );
    if (!this.part.visible) return null; // an edit's part is only to look at
    this.raycaster.setFromCamera(ndc, this.camera);
    const targets = this.output.visible ? [this.input, this.output] : [this.input];
    const hits = this.raycaster.intersectObjects(targets, true);
    const first = hits.find((h) => h.object.isMesh);
    if (!first) return null;
    const { role, faceSurfaces } = first.object.userData;
    return { role, surface: faceSurfaces[first.faceIndex], object: first.object, point: first.point };
  }

  pointerDown(event) {
    if (event.button === 0) this.down = { x: event.clientX, y: event.clientY };
  }

  pointerUp(event) {
    const down = this.down;
    this.down = null;
    if (!down || event.button !== 0) return;
    if (Math.hypot(event.clientX - down.x, event.clientY - down.y) > CLICK_SLOP) return; // a drag turns the view
    const found = this.hit(event.clientX, event.clientY);
    if (found && found.role === "input" && found.surface !== NO_SURFACE) {
      this.onPick(this.surfaces[found.surface].name);
    }
  }

  pointerMove(event) {
    if (event.buttons) return;
    const found = this.hit(event.clientX, event.clientY);
    const surface = found && found.role === "input" && found.surface !== NO_SURFACE ? found.surface : null;
    this.setHovered(surface, event.clientX, event.clientY);
  }

  setHovered(surface, x, y) {
    if (surface !== this.hovered) {
      this.hovered = surface;
      this.recolor();
    }
    this.onHover(surface === null ? null : this.surfaces[surface].label, x, y);
  }

  /**
   * Where on the screen (client coordinates) a click would land on the surface `name`: the centre
   * of its largest visible triangle on the input, or null when none of it is in view. For tests.
   */
  screenPoint(name) {
    const index = this.surfaceIndex(name);
    if (index < 0) return null;
    const rect = this.canvas.getBoundingClientRect();
    const a = new THREE.Vector3();
    const b = new THREE.Vector3();
    const c = new THREE.Vector3();
    let best = null;
    for (const mesh of this.input.children) {
      const { faceSurfaces } = mesh.userData;
      const position = mesh.geometry.getAttribute("position");
      const indices = mesh.geometry.getIndex().array;
      for (let t = 0; t < faceSurfaces.length; t++) {
        if (faceSurfaces[t] !== index) continue;
        a.fromBufferAttribute(position, indices[3 * t]).project(this.camera);
        b.fromBufferAttribute(position, indices[3 * t + 1]).project(this.camera);
        c.fromBufferAttribute(position, indices[3 * t + 2]).project(this.camera);
        const area = Math.abs((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
        if (best && area <= best.area) continue;
        const x = rect.left + (((a.x + b.x + c.x) / 3 + 1) / 2) * rect.width;
        const y = rect.top + ((1 - (a.y + b.y + c.y) / 3) / 2) * rect.height;
        if (x < rect.left + 2 || x > rect.right - 2 || y < rect.top + 2 || y > rect.bottom - 2) continue;
        const found = this.hit(x, y);
        if (found && found.role === "input" && found.surface === index) best = { area, x, y };
      }
    }
    return best ? { x: best.x, y: best.y } : null;
  }
}

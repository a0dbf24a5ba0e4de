// The simulated S1 in 3D: the body tree and primitive geoms of its MJCF (GET /v1/robot), posed from the
// simulator's state stream (WS /v1/robot/state, relayed by CORTEX). MuJoCo is z-up; so is this scene.
import * as THREE from "three";

function quaternion([w, x, y, z]) { return new THREE.Quaternion(x, y, z, w); }

function geometry({ shape, size }) {
  // MuJoCo's capsule and cylinder run along their local z; three.js builds them along y.
  let built;
  switch (shape) {
    case "sphere": return new THREE.SphereGeometry(size[0], 16, 12);
    case "ellipsoid": return new THREE.SphereGeometry(1, 16, 12).scale(size[0], size[1], size[2]);
    case "box": return new THREE.BoxGeometry(2 * size[0], 2 * size[1], 2 * size[2]);
    case "capsule": built = new THREE.CapsuleGeometry(size[0], 2 * size[1], 6, 12); break;
    case "cylinder": built = new THREE.CylinderGeometry(size[0], size[0], 2 * size[1], 16); break;
    default: return null;
  }
  return built.rotateX(Math.PI / 2);
}

export class RobotView {
  constructor(canvas) {
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xf4f4f4);
    this.camera = new THREE.PerspectiveCamera(40, canvas.width / canvas.height, 0.05, 20);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(2.6, 1.4, 1.5);
    this.camera.lookAt(0, 0, 0.9);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x444444, 2.0));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(2, 2, 4);
    this.scene.add(sun);
    this.joints = []; // [joint index in sim_state.q, object rotated about axis, axis]
    this.updates = 0;
    this.frames = 0;
  }

  async load(url) {
    const model = await (await fetch(url)).json();
    const objects = [];
    for (const body of model.bodies) {
      const frame = new THREE.Group();
      frame.position.fromArray(body.pos);
      frame.quaternion.copy(quaternion(body.quat));
      const moving = new THREE.Group(); // the hinge turns this about its axis, in the body frame
      frame.add(moving);
      for (const geom of body.geoms) {
        const shape = geometry(geom);
        if (!shape) continue;
        const [r, g, b, a] = geom.rgba;
        const material = new THREE.MeshStandardMaterial({ color: new THREE.Color(r, g, b), transparent: a < 1, opacity: a });
        const mesh = new THREE.Mesh(shape, material);
        mesh.position.fromArray(geom.pos);
        mesh.quaternion.copy(quaternion(geom.quat));
        moving.add(mesh);
      }
      if (body.hinge) this.joints.push([body.hinge.index, moving, new THREE.Vector3().fromArray(body.hinge.axis)]);
      (body.parent < 0 ? this.scene : objects[body.parent]).add(frame);
      objects.push(moving);
    }
    this.pose(model.home);
    this.render();
  }

  pose(q) {
    for (const [index, object, axis] of this.joints) object.quaternion.setFromAxisAngle(axis, q[index]);
  }

  follow(url) {
    const socket = new WebSocket(url);
    socket.onmessage = (event) => {
      const message = JSON.parse(event.data);
      if (message.type !== "sim_state") return;
      this.pose(message.q);
      this.updates++;
      this.mode = message.mode;
    };
    socket.onclose = () => setTimeout(() => this.follow(url), 1000); // the simulator may restart
    const loop = () => { this.render(); requestAnimationFrame(loop); };
    requestAnimationFrame(loop);
  }

  render() {
    this.renderer.render(this.scene, this.camera);
    this.frames++;
  }
}

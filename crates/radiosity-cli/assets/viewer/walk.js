// First-person walk: PointerLockControls for the mouse, WASD (and the arrows) to move at a
// speed in m/s, Shift to run (×3), the eye at a height in metres above the floor: the first
// surface straight below the eye (glTF is y-up), found again after every half metre walked,
// or the model's lowest point where nothing is below.
import { PointerLockControls } from 'three/addons/controls/PointerLockControls.js';

const KEYS = {
  KeyW: 'forward', ArrowUp: 'forward', KeyS: 'back', ArrowDown: 'back',
  KeyA: 'left', ArrowLeft: 'left', KeyD: 'right', ArrowRight: 'right',
};

export class Walk {
  constructor(camera, element, floorBelow) {
    this.controls = new PointerLockControls(camera, element);
    this.camera = camera;
    this.floorBelow = floorBelow; // (position) => y of the floor under it
    this.floorY = 0;
    this.floorAt = null; // where the floor was last looked for
    this.speed = 1.4;     // m/s, a walking pace
    this.eyeHeight = 1.6; // m
    this.pressed = new Set();
    this.running = false;
    document.addEventListener('keydown', (e) => {
      if (!this.active) return;
      if (KEYS[e.code]) this.pressed.add(KEYS[e.code]);
      if (e.key === 'Shift') this.running = true;
    });
    document.addEventListener('keyup', (e) => {
      if (KEYS[e.code]) this.pressed.delete(KEYS[e.code]);
      if (e.key === 'Shift') this.running = false;
    });
  }

  get active() { return this.controls.isLocked; }

  start() {
    this.camera.up.set(0, 1, 0);
    this.findFloor();
    this.camera.position.y = this.floorY + this.eyeHeight;
    this.controls.lock();
  }

  // A ray cast per frame would cost a big model its frame rate; every half metre is enough
  // to step onto a raised floor.
  findFloor() {
    const p = this.camera.position;
    if (this.floorAt && Math.hypot(p.x - this.floorAt.x, p.z - this.floorAt.z) < 0.5) return;
    this.floorY = this.floorBelow(p);
    this.floorAt = p.clone();
  }

  stop() { this.controls.unlock(); }

  update(dt) {
    if (!this.active) return;
    // dt is capped so that a tab coming back from the background does not jump; 0.5 s keeps
    // the speed true down to 2 frames/s (a big model on software WebGL).
    const d = this.speed * (this.running ? 3 : 1) * Math.min(dt, 0.5);
    const f = (this.pressed.has('forward') ? 1 : 0) - (this.pressed.has('back') ? 1 : 0);
    const r = (this.pressed.has('right') ? 1 : 0) - (this.pressed.has('left') ? 1 : 0);
    if (f) this.controls.moveForward(f * d);
    if (r) this.controls.moveRight(r * d);
    this.findFloor();
    this.camera.position.y = this.floorY + this.eyeHeight;
  }
}

// First-person walk: PointerLockControls for the mouse, WASD (and the arrows) to move at a
// speed in m/s, Shift to run (×3), the eye at a height in metres above the model's floor
// (the lowest point of its bounding box, along +y: glTF is y-up).
import { PointerLockControls } from 'three/addons/controls/PointerLockControls.js';

const KEYS = {
  KeyW: 'forward', ArrowUp: 'forward', KeyS: 'back', ArrowDown: 'back',
  KeyA: 'left', ArrowLeft: 'left', KeyD: 'right', ArrowRight: 'right',
};

export class Walk {
  constructor(camera, element, floorY) {
    this.controls = new PointerLockControls(camera, element);
    this.camera = camera;
    this.floorY = floorY;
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
    this.camera.position.y = this.floorY + this.eyeHeight;
    this.controls.lock();
  }

  stop() { this.controls.unlock(); }

  update(dt) {
    if (!this.active) return;
    const d = this.speed * (this.running ? 3 : 1) * Math.min(dt, 0.1);
    const f = (this.pressed.has('forward') ? 1 : 0) - (this.pressed.has('back') ? 1 : 0);
    const r = (this.pressed.has('right') ? 1 : 0) - (this.pressed.has('left') ? 1 : 0);
    if (f) this.controls.moveForward(f * d);
    if (r) this.controls.moveRight(r * d);
    this.camera.position.y = this.floorY + this.eyeHeight;
  }
}

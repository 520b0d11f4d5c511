// The grasp of the selected level: a sphere per contact (and a faded one seen through the mesh), its inward normal as an arrow that ends
// at the contact (the direction a fingertip pushes), and its friction cone: the forces the contact
// can transmit, half-angle atan(mu) about the inward normal, drawn with its apex at the contact
// and opening outwards (where the finger is), translucent.
import * as THREE from 'three';

export const CONTACT_COLOR = 0xff2020;  // the screenshot test counts these pixels
export const NORMAL_COLOR = 0x202830;
export const CONE_COLOR = 0xffa826;

const SPHERE_RADIUS = 0.04;
const ARROW_LENGTH = 0.32;
const CONE_SLANT = 0.2;

// The rim of a cone and four of its generators, in ConeGeometry's frame (apex at +h/2).
function coneOutline(radius, h, material) {
  const points = [];
  const S = 48;
  for (let k = 0; k < S; ++k) {
    for (const j of [k, k + 1]) {
      const a = (2 * Math.PI * j) / S;
      points.push(new THREE.Vector3(radius * Math.cos(a), -h / 2, radius * Math.sin(a)));
    }
  }
  for (let k = 0; k < 4; ++k) {
    const a = (Math.PI * k) / 2;
    points.push(new THREE.Vector3(0, h / 2, 0),
                new THREE.Vector3(radius * Math.cos(a), -h / 2, radius * Math.sin(a)));
  }
  return new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(points), material);
}

export class ContactMarkers {
  constructor(scene, mu) {
    this.group = new THREE.Group();
    scene.add(this.group);
    this.halfAngle = Math.atan(Math.max(0, mu));
    this.sphere = new THREE.SphereGeometry(SPHERE_RADIUS, 24, 16);
    // Unlit: the contact colour is exact on screen whatever the lighting.
    this.sphereMaterial = new THREE.MeshBasicMaterial({color: CONTACT_COLOR});
    // A faded copy drawn through the mesh: contacts on the far side stay visible as ghosts.
    this.ghostMaterial = new THREE.MeshBasicMaterial({color: CONTACT_COLOR, transparent: true,
                                                      opacity: 0.3, depthTest: false,
                                                      depthWrite: false});
    this.coneMaterial = new THREE.MeshBasicMaterial({
      color: CONE_COLOR, transparent: true, opacity: 0.28, depthWrite: false, side: THREE.DoubleSide,
    });
    this.coneEdgeMaterial = new THREE.LineBasicMaterial({color: 0xb06a00, transparent: true,
                                                         opacity: 0.8});
    this.normals = new THREE.Group();
    this.cones = new THREE.Group();
    this.group.add(this.normals, this.cones);
  }

  // contacts, normals: [[x, y, z], ...] in the normalised frame; normals inward and unit.
  show(contacts, normals) {
    // The previous level's arrows and cones own their geometry: free it.
    for (const arrow of this.normals.children) arrow.dispose();
    this.cones.traverse((o) => {
      if (o.geometry) o.geometry.dispose();
    });
    for (const g of [this.normals, this.cones]) g.clear();
    for (const child of [...this.group.children]) {
      if (child !== this.normals && child !== this.cones) this.group.remove(child);
    }
    const up = new THREE.Vector3(0, 1, 0);
    contacts.forEach((c, i) => {
      const p = new THREE.Vector3(...c);
      const n = new THREE.Vector3(...normals[i]).normalize();
      const sphere = new THREE.Mesh(this.sphere, this.sphereMaterial);
      sphere.position.copy(p);
      sphere.renderOrder = 2;
      this.group.add(sphere);
      const ghost = new THREE.Mesh(this.sphere, this.ghostMaterial);
      ghost.position.copy(p);
      ghost.renderOrder = 20;
      this.group.add(ghost);

      const arrow = new THREE.ArrowHelper(n, p.clone().addScaledVector(n, -ARROW_LENGTH),
                                          ARROW_LENGTH - SPHERE_RADIUS, NORMAL_COLOR, 0.07, 0.04);
      this.normals.add(arrow);

      if (this.halfAngle > 1e-3) {
        const h = CONE_SLANT * Math.cos(this.halfAngle);
        const radius = CONE_SLANT * Math.sin(this.halfAngle);
        const geo = new THREE.ConeGeometry(radius, h, 32, 1, true);
        const cone = new THREE.Mesh(geo, this.coneMaterial);
        // ConeGeometry has its apex at +y, h/2 from its centre: turn +y into n, so the apex is
        // the contact and the base lies outside the object.
        cone.quaternion.setFromUnitVectors(up, n);
        cone.position.copy(p).addScaledVector(n, -h / 2);
        cone.renderOrder = 3;
        cone.add(coneOutline(radius, h, this.coneEdgeMaterial));
        this.cones.add(cone);
      }
    });
  }

  setNormalsVisible(on) { this.normals.visible = on; }
  setConesVisible(on) { this.cones.visible = on; }
}

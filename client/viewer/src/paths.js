// The path each contact took through the levels (the paper's Fig. 12 dotted lines): the contact
// midpoints of every move on every level, top level first, as a dashed polyline per contact, with
// a dot where each level's hill climbing ended (but on the selected level). Drawn over the mesh (no depth test): the coarse
// levels' points lie slightly off the finer surfaces and would otherwise be hidden.
import * as THREE from 'three';
import {Line2} from 'three/examples/jsm/lines/Line2.js';
import {LineGeometry} from 'three/examples/jsm/lines/LineGeometry.js';
import {LineMaterial} from 'three/examples/jsm/lines/LineMaterial.js';

export const PATH_COLOR = 0x1f4fd8;

export class ContactPaths {
  constructor(scene, paths) {
    this.group = new THREE.Group();
    this.group.renderOrder = 10;
    scene.add(this.group);
    this.material = new LineMaterial({
      color: PATH_COLOR, linewidth: 3, dashed: true, dashSize: 0.03, gapSize: 0.02,
      depthTest: false, transparent: true, opacity: 0.95,
    });
    this.dotMaterial = new THREE.MeshBasicMaterial({color: PATH_COLOR, depthTest: false,
                                                    transparent: true});
    this.dot = new THREE.SphereGeometry(0.014, 12, 8);
    this.dots = [];  // {level, mesh}
    for (const path of paths) {
      if (path.length === 0) continue;
      const positions = path.flatMap((q) => q.p);
      if (path.length >= 2) {
        const geo = new LineGeometry();
        geo.setPositions(positions);
        const line = new Line2(geo, this.material);
        line.computeLineDistances();
        line.renderOrder = 10;
        this.group.add(line);
      }
      // one dot at the end of each level's stretch: the level's final contact
      for (let k = 0; k < path.length; ++k) {
        if (k + 1 < path.length && path[k + 1].level === path[k].level) continue;
        const dot = new THREE.Mesh(this.dot, this.dotMaterial);
        dot.position.set(...path[k].p);
        dot.renderOrder = 11;
        this.group.add(dot);
        this.dots.push({level: path[k].level, mesh: dot});
      }
    }
  }

  setResolution(w, h) { this.material.resolution.set(w, h); }
  setVisible(on) { this.group.visible = on; }
  // The selected level's dots are hidden: its contacts are the red spheres there.
  highlight(level) {
    for (const d of this.dots) d.mesh.visible = d.level !== level;
  }
}

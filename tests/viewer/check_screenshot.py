#!/usr/bin/python3
"""Pixel checks of a screenshot of graspd's viewer page, and the negative-control page.

  check_screenshot.py strip-contacts IN.html OUT.html   # the same page, its scene without contacts
  check_screenshot.py check SHOT.png --contacts yes|no [--panel-width PX]

`check` looks at the 3-D view only (the left part of the window; the panel is on the right) and
fails (exit 1, with the counts) unless the image is not one colour, enough pixels have the mesh's
grey-blue, and the contact red (#ff2020, drawn unlit) is present (yes: at least MIN_CONTACT
pixels) or absent (no: fewer than MAX_STRAY pixels). Debian's python3-pil, else matplotlib.
"""
import json
import re
import sys

MIN_CONTACT = 40     # a contact sphere is ~15 px across at 1000x800
MAX_STRAY = 5
MIN_MESH_FRACTION = 0.02
SCENE_RE = re.compile(r'(<script type="application/json" id="graspd-scene">)(.*?)(</script>)', re.S)


def load_rgb(path):
    """Rows of (r, g, b) tuples, 0..255."""
    try:
        from PIL import Image
        im = Image.open(path).convert('RGB')
        w, h = im.size
        data = list(im.getdata())
        return w, h, [data[y * w:(y + 1) * w] for y in range(h)]
    except ImportError:
        import matplotlib.image
        a = matplotlib.image.imread(path)
        h, w = a.shape[0], a.shape[1]
        scale = 255 if a.dtype.kind == 'f' else 1
        return w, h, [[tuple(int(round(c * scale)) for c in a[y][x][:3]) for x in range(w)]
                      for y in range(h)]


def is_contact(r, g, b):
    return r >= 200 and g <= 90 and b <= 90


def is_mesh(r, g, b):
    # the mesh's #9aa7b4 under the lights: grey with a little blue, neither white nor black
    return 40 < r < 235 and b >= r and abs(r - g) < 40 and b - r < 70


def check(path, want_contacts, panel_width):
    w, h, rows = load_rgb(path)
    view = [px for row in rows for px in row[:max(1, w - panel_width)]]
    contact = sum(1 for p in view if is_contact(*p))
    mesh = sum(1 for p in view if is_mesh(*p))
    colours = len(set(view))
    print(f'{path}: {w}x{h}, 3-D view {len(view)} px: contact-red {contact}, mesh {mesh}, '
          f'{colours} distinct colours')
    errors = []
    if colours < 20:
        errors.append(f'the view is (nearly) one colour ({colours} colours): nothing was rendered')
    if mesh < MIN_MESH_FRACTION * len(view):
        errors.append(f'only {mesh} mesh-coloured pixels (want >= {MIN_MESH_FRACTION:.0%})')
    if want_contacts and contact < MIN_CONTACT:
        errors.append(f'only {contact} contact-red pixels (want >= {MIN_CONTACT})')
    if not want_contacts and contact >= MAX_STRAY:
        errors.append(f'{contact} contact-red pixels in a scene without contacts')
    for e in errors:
        print('FAIL: ' + e)
    return 1 if errors else 0


def strip_contacts(src, dst):
    page = open(src, encoding='utf-8').read()
    m = SCENE_RE.search(page)
    if not m:
        sys.exit(f'{src}: no graspd-scene script')
    scene = json.loads(m.group(2))
    plan = scene['plan']
    for grasp in [plan['final']] + plan['levels']:
        grasp['contacts'], grasp['normals'] = [], []
    scene['paths'] = []
    text = json.dumps(scene, separators=(',', ':')).replace('<', '\\u003c')
    with open(dst, 'w', encoding='utf-8') as out:
        out.write(page[:m.start(2)] + text + page[m.end(2):])


def main(argv):
    if len(argv) == 4 and argv[1] == 'strip-contacts':
        strip_contacts(argv[2], argv[3])
        return 0
    if len(argv) >= 4 and argv[1] == 'check' and argv[3] == '--contacts':
        panel = int(argv[6]) if len(argv) == 7 and argv[5] == '--panel-width' else 400
        return check(argv[2], argv[4] == 'yes', panel)
    print(__doc__)
    return 2


if __name__ == '__main__':
    sys.exit(main(sys.argv))

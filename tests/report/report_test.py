#!/usr/bin/env python3
"""The HTML report and the preview of `arbormesh mesh`, end to end, on a small L-system tree.

  report_test.py ARBORMESH INPUT.mtg WORKDIR

- `--report r.html --preview p.png` (with --min-radius, so that regularization prunes twigs)
  and the same run with `--report r.json`: every figure of the HTML (data-key/data-value) equals
  the JSON report embedded in it (same run: times and memory too), and the mesh's figures equal
  the JSON run's (counts and quality are deterministic; the pictures' determinism is
  tests/report/render_test.cpp's).
- Nothing external: a Content-Security-Policy of default-src 'none', no URL but data: and #
  fragments in src/href, no script but the JSON data block; Chromium's own network log of the
  page holds no request to anything but the file itself and data: URLs.
- Headless Chromium's screenshot of the page is not blank: the views are there in the part
  colours (joint blue, bark brown) and the quality scale's greens.
- Each view's PNG in the HTML is not blank; the preview is 480 pixels high, front and side,
  with bark and joint pixels and nothing in other hues.
- `--preview x.jpg` is refused, naming the option, and writes nothing.
- Two trees in one file: one report with a section each, one preview each.
Exit 77 (skipped) without Chromium.
"""
import base64
import html.parser
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402
import png  # noqa: E402

failures = []


def check(ok, what):
    print(('ok   ' if ok else 'FAIL ') + what)
    if not ok:
        failures.append(what)
    return ok


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


def json_at(doc, key):
    for part in key.split('/'):
        doc = doc[int(part)] if isinstance(doc, list) else doc[part]
    return doc


class Scan(html.parser.HTMLParser):
    """Every data-key/data-value, URL attribute, script and view image of the page."""

    def __init__(self):
        super().__init__()
        self.figures, self.urls, self.scripts, self.views, self.csp = [], [], [], [], None
        self.view, self.in_script, self.json_text = None, False, ''

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if 'data-key' in a:
            self.figures.append((a['data-key'], a.get('data-value')))
        for name in ('src', 'href', 'xlink:href', 'action', 'poster', 'data'):
            if name in a:
                self.urls.append((tag, a[name]))
        if tag == 'meta' and a.get('http-equiv', '').lower() == 'content-security-policy':
            self.csp = a.get('content')
        if tag == 'script':
            self.scripts.append(a)
            self.in_script = a.get('type') == 'application/json'
        if tag == 'svg' and a.get('class') == 'view':
            self.view = a.get('data-view')
        if tag == 'image' and self.view is not None:
            self.views.append((self.view, a.get('href', '')))
        if tag == 'link':
            self.urls.append((tag, a.get('href', '')))

    def handle_endtag(self, tag):
        if tag == 'script':
            self.in_script = False
        if tag == 'svg':
            self.view = None

    def handle_data(self, data):
        if self.in_script:
            self.json_text += data


def hues(image):
    """Counts of pixels in the report's colours (shaded: by hue, not exact values)."""
    rgb = image[:, :, :3].astype(int)
    r, g, b = rgb[:, :, 0], rgb[:, :, 1], rgb[:, :, 2]
    white = (r > 245) & (g > 245) & (b > 245)
    return {
        'drawn': int((~white).sum()),
        'joint': int(((b > r + 40) & (b > g + 10)).sum()),                     # blue
        'bark': int(((r > b + 40) & (r >= g) & (g >= b) & (r - g > 15)).sum()),  # brown / tan
        'green': int(((g > r + 30) & (g > b + 30)).sum()),                    # good elements
    }


def main():
    arbormesh, tree, work = sys.argv[1:4]
    chromium = shutil.which('chromium') or shutil.which('chromium-browser')
    if not chromium:
        print('SKIP: Chromium not found (Debian package chromium; scripts/setup.sh installs it)')
        return 77
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    options = ['--min-radius', '0.04', '--threads', '2', '-q']
    w = lambda *p: os.path.join(work, *p)  # noqa: E731

    # Usage: a preview that is not a PNG.
    bad = run([arbormesh, 'mesh', tree, '-o', w('bad.msh'), '--preview', w('bad.jpg')] + options)
    check(bad.returncode == 1 and '--preview' in bad.stderr and 'arbormesh: error' in bad.stderr,
          '--preview bad.jpg: exit 1 naming the option (%d: %s)' % (bad.returncode, bad.stderr.strip()))
    check(not os.path.exists(w('bad.msh')) and not os.path.exists(w('bad.jpg')), '--preview bad.jpg: nothing written')

    for name in ('a',):
        os.makedirs(w(name))
        r = run([arbormesh, 'mesh', tree, '-o', w(name, 't.msh'), '--report', w(name, 'r.html'),
                 '--preview', w(name, 'p.png')] + options)
        if not check(r.returncode == 0, 'mesh with --report r.html --preview p.png (%s)' % r.stderr.strip()):
            return 1
    os.makedirs(w('json'))
    r = run([arbormesh, 'mesh', tree, '-o', w('json', 't.msh'), '--report', w('json', 'r.json')] + options)
    check(r.returncode == 0, 'mesh with --report r.json')
    separate = json.load(open(w('json', 'r.json')))

    text = open(w('a', 'r.html'), encoding='utf-8').read()
    scan = Scan()
    scan.feed(text)
    embedded = json.loads(scan.json_text)

    # The figures against the JSON reports.
    check(len(scan.figures) >= 30, '%d figures with data-key' % len(scan.figures))
    must = ['trees/0/volume/tetrahedra', 'trees/0/quality/min_dihedral_deg', 'trees/0/quality/max_radius_edge',
            'trees/0/input/nodes', 'trees/0/regularized_nodes', 'trees/0/seconds/joints',
            'trees/0/stage_peak_memory_mib/tetrahedralize', 'seconds_total', 'peak_memory_mib']
    keys = {k for k, _ in scan.figures}
    check(all(k in keys for k in must), 'the main figures are there: ' + ', '.join(k for k in must if k not in keys))
    bad_same, bad_other = [], []
    for key, value in scan.figures:
        want = json_at(embedded, key)
        if isinstance(want, list):
            want = len(want)
        if not np.isclose(float(value), float(want), rtol=1e-12, atol=0):
            bad_same.append('%s: %s vs %s' % (key, value, want))
        if re.search(r'seconds|memory', key):
            continue
        other = json_at(separate, key)
        other = len(other) if isinstance(other, list) else other
        if not np.isclose(float(value), float(other), rtol=1e-12, atol=0):
            bad_other.append('%s: %s vs %s' % (key, value, other))
    check(not bad_same, 'every figure equals the embedded JSON report of the same run ' + '; '.join(bad_same[:5]))
    check(not bad_other, 'mesh figures equal the --report r.json run ' + '; '.join(bad_other[:5]))
    check(embedded['trees'][0]['regularization'] == separate['trees'][0]['regularization'] and
          any('pruned' in line for line in embedded['trees'][0]['regularization']),
          'regularization pruned twigs: %s' % embedded['trees'][0]['regularization'])
    check('Pruned:' in text and 'node(s) removed' in text, 'the pruned twigs are listed and drawn')
    stages = embedded['trees'][0]['stage_peak_memory_mib']
    check(stages and all(v > 0 for v in stages.values()) and
          list(stages) == list(embedded['trees'][0]['seconds']),
          'a peak memory per stage in the JSON: %s' % stages)

    # Nothing fetched.
    check(scan.csp is not None and "default-src 'none'" in scan.csp, 'Content-Security-Policy default-src none')
    external = [u for _, u in scan.urls if not (u.startswith('data:') or u.startswith('#'))]
    check(not external, 'no URL but data: and #fragments: %s' % external[:3])
    check(all(s.get('type') == 'application/json' for s in scan.scripts), 'no script but the JSON data block')
    check(not re.search(r'@import|url\(', text), 'no @import or url() in the styles')

    # Every view's own PNG is drawn.
    check(len(scan.views) >= 12, '%d views (3 colourings x 3 views, close-ups)' % len(scan.views))
    for view, href in scan.views:
        tmp = w('view.png')
        open(tmp, 'wb').write(base64.b64decode(href.split(',', 1)[1]))
        image = png.read_png(tmp)
        h = hues(image)
        check(h['drawn'] > 0.03 * image.shape[0] * image.shape[1],
              'view "%s" %dx%d: %.1f%% drawn' % (view, image.shape[1], image.shape[0],
                                                  100.0 * h['drawn'] / image.shape[0] / image.shape[1]))

    # Chromium: the page rendered, and its network log.
    shot, netlog = w('shot.png'), w('net.json')
    profile = tempfile.mkdtemp(prefix='chromium-', dir=work)
    # The browser's own traffic (updates, sign-in, dictionaries) off: what is left is the page's.
    c = run([chromium, '--headless', '--no-sandbox', '--disable-gpu', '--hide-scrollbars', '--no-first-run',
             '--disable-background-networking', '--disable-component-update', '--disable-sync',
             '--disable-domain-reliability', '--disable-spell-checking', '--disable-features=OptimizationHints',
             '--user-data-dir=' + profile, '--window-size=1400,2000', '--screenshot=' + shot,
             '--log-net-log=' + netlog, 'file://' + os.path.abspath(w('a', 'r.html'))], timeout=120)
    if not check(c.returncode == 0 and os.path.exists(shot), 'chromium --headless --screenshot (%s)' % c.stderr[-300:]):
        return 1
    image = png.read_png(shot)
    h = hues(image)
    print('screenshot %dx%d: %s' % (image.shape[1], image.shape[0], h))
    check(image.shape[0] == 2000 and image.shape[1] == 1400, 'the screenshot is the window size')
    check(h['drawn'] > 0.03 * image.size / image.shape[2], 'the page is not blank')
    check(h['joint'] > 20000 and h['bark'] > 10000 and h['green'] > 20000,
          'the views are drawn in the part and quality colours')
    # Requests the page started have its origin (a file's: "null") as initiator; the browser's own
    # (updates, sign-in, which no flag turns off entirely) have "not an origin".
    log = open(netlog, encoding='utf-8', errors='replace').read().rstrip()
    try:
        events = json.loads(log)['events']
    except ValueError:  # cut short: the events written so far
        events = json.loads(log.rstrip(',').rstrip() + ']}')['events']
    requests = [e['params'] for e in events if 'initiator' in e.get('params', {}) and 'url' in e['params']]
    fetched = sorted({p['url'] for p in requests if p['initiator'] != 'not an origin'
                      and not p['url'].startswith(('file:', 'data:'))})
    check(len(events) > 100 and not fetched,
          'the page requested nothing from the network (%d events, %d browser requests): %s'
          % (len(events), len(requests), fetched[:5]))

    # The preview.
    image = png.read_png(w('a', 'p.png'))
    h = hues(image)
    print('preview %dx%d: %s' % (image.shape[1], image.shape[0], h))
    check(image.shape[0] == 480 and 200 < image.shape[1] < 1500, 'preview 480 pixels high, two views wide')
    check(h['drawn'] > 0.1 * image.shape[0] * image.shape[1], 'preview not blank')
    check(h['joint'] > 5000 and h['bark'] > 2000 and h['green'] == 0, 'preview coloured by part kind only')

    # Several trees: one report covering each, one preview per tree.
    open(w('two.swc'), 'w').write('# unit: m\n1 1 0 0 0 0.15 -1\n2 1 0 0 2.5 0.15 1\n3 1 0 0 5 0.15 2\n'
                                  '4 1 3 0 0 0.1 -1\n5 1 3 0 2 0.1 4\n6 1 3 0 4 0.1 5\n')
    r = run([arbormesh, 'mesh', w('two.swc'), '-o', w('two.msh'), '--report', w('two.html'),
             '--preview', w('two.png'), '-q'])
    if check(r.returncode == 0, 'two trees: mesh (%s)' % r.stderr.strip()):
        two = Scan()
        two.feed(open(w('two.html'), encoding='utf-8').read())
        doc = json.loads(two.json_text)
        tets = [v for k, v in two.figures if k.endswith('/volume/tetrahedra')]
        check(len(doc['trees']) == 2 and tets == [str(t['volume']['tetrahedra']) for t in doc['trees']],
              'two trees: one section each, their figures from their own JSON (%s)' % tets)
        check(len(two.views) == 24, 'two trees: %d views' % len(two.views))
        check(all(png.read_png(w('two_%d.png' % k)).shape[0] == 480 for k in (0, 1)), 'two trees: two previews')

    print('%d failure(s)' % len(failures))
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())

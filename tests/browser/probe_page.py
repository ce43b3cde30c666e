#!/usr/bin/env python3
"""Probe a page in headless Chromium and write what it shows as JSON.

usage: probe_page.py PAGE.html PROBES.json OUT.json
           [--screenshot SHOT.png [--shot-fragment FRAG]] [--window W H]
           [--chromium PATH] [--timeout S] [--probe-timeout S]

PROBES.json: [{"group": name, "x": int, "y": int, "via": "fragment"|"keys"}]

Exit codes: 0 the run worked (values are not judged here), 2 usage error,
3 Chromium could not start, a wait timed out or the page failed.
"""

import argparse
import json
import os
import signal
import sys
import time
import urllib.parse

sys.dont_write_bytecode = True  # leave no __pycache__ beside the script
import cdp  # noqa: E402

READY_JS = """(async () => {
  if (!window.fbviewReady)
    throw new Error('window.fbviewReady is not defined');
  await window.fbviewReady;
  return true;
})()"""

POS_JS = """(() => {
  const e = document.querySelector('#probe-pos');
  return e && {group: e.getAttribute('data-group'),
               x: e.getAttribute('data-x'), y: e.getAttribute('data-y')};
})()"""

CLICK_TAB_JS = """((group) => {
  const b = document.querySelector(
      'button.group-tab[data-group="' + CSS.escape(group) + '"]');
  if (!b) throw new Error('no button.group-tab for group ' + group);
  b.click();
  return true;
})(%s)"""

# Clearing the hash first (replaceState fires no event) makes the assignment
# fire hashchange even when the hash already had the target value.
SET_HASH_JS = "history.replaceState(null, '', '#'); location.hash = %s; true"

FRAME_JS = """new Promise(done => {
  setTimeout(done, 1000);
  requestAnimationFrame(() => requestAnimationFrame(done));
})"""

# Everything read after each probe, in one evaluate.
READ_JS = """JSON.stringify((() => {
  const attr = (el, name) => el ? el.getAttribute(name) : null;
  const text = el => el ? el.textContent.trim() : null;
  const all = sel => Array.from(document.querySelectorAll(sel));
  const pos = document.querySelector('#probe-pos');
  const probe = {};
  for (const tr of all('#probe tr[data-file]'))
    probe[tr.getAttribute('data-file')] = {
      value: attr(tr.querySelector('td.value'), 'data-value'),
      stored: text(tr.querySelector('td.stored'))};
  const rules = {};
  for (const tr of all('#rules tr[data-rule]'))
    rules[tr.getAttribute('data-rule')] = tr.hasAttribute('data-value')
        ? tr.getAttribute('data-value')
        : attr(tr.querySelector('[data-value]'), 'data-value');
  const samples = all('#samples tr.sample').map(tr => {
    const columns = {};
    for (const td of tr.querySelectorAll('td[data-column]'))
      columns[td.getAttribute('data-column')] = td.getAttribute('data-value');
    return {index: attr(tr, 'data-index'),
            excluded: attr(tr, 'data-excluded'),
            classes: Array.from(tr.classList),
            columns,
            weight: attr(tr.querySelector('td.weight'), 'data-value')};
  });
  const pad = document.querySelector('#padding');
  const none = document.querySelector('#no-samples');
  return {
    pos: pos && {group: attr(pos, 'data-group'), x: attr(pos, 'data-x'),
                 y: attr(pos, 'data-y')},
    probe, rules, samples,
    padding: pad && {nearest: attr(pad, 'data-nearest'),
                     corners: attr(pad, 'data-corners'), text: text(pad)},
    no_samples_visible: !!none && !none.hidden
        && getComputedStyle(none).display !== 'none'
        && getComputedStyle(none).visibility !== 'hidden'
        && none.getClientRects().length > 0,
    hash: location.hash,
  };
})())"""

KEY_FOR = {(1, 0): "ArrowRight", (-1, 0): "ArrowLeft",
           (0, 1): "ArrowUp", (0, -1): "ArrowDown"}


class ProbeError(Exception):
    """The page did not get where a probe asked (exit code 3)."""


class UsageError(Exception):
    """Bad arguments or probe file (exit code 2)."""


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("page")
    p.add_argument("probes")
    p.add_argument("out")
    p.add_argument("--screenshot", metavar="SHOT.png")
    p.add_argument("--shot-fragment", metavar="FRAG")
    p.add_argument("--window", nargs=2, type=int, metavar=("W", "H"),
                   default=(1400, 900))
    p.add_argument("--flat", action="store_true",
                   help="write OUT as KEY<TAB>VALUE lines (for readers without JSON)")
    p.add_argument("--chromium", default=cdp.DEFAULT_CHROMIUM)
    p.add_argument("--timeout", type=float, default=30.0,
                   help="seconds for start, load and fbviewReady (30)")
    p.add_argument("--probe-timeout", type=float, default=10.0,
                   help="seconds for each probe to be reached (10)")
    args = p.parse_args(argv)
    if args.shot_fragment is not None and not args.screenshot:
        p.error("--shot-fragment needs --screenshot")
    if min(args.window) <= 0:
        p.error("--window needs positive W and H")
    if not os.path.isfile(args.page):
        p.error(f"no such page: {args.page}")
    return args


def load_probes(path):
    """Read and check PROBES.json."""
    try:
        with open(path) as f:
            probes = json.load(f)
    except (OSError, ValueError) as e:
        raise UsageError(f"cannot read probes {path}: {e}") from e
    if not isinstance(probes, list):
        raise UsageError(f"{path}: expected a list of probes")
    for i, pr in enumerate(probes):
        ok = (isinstance(pr, dict) and isinstance(pr.get("group"), str)
              and all(type(pr.get(k)) is int for k in ("x", "y"))
              and pr.get("via") in ("fragment", "keys"))
        if not ok:
            raise UsageError(f"{path}: probe {i} is not "
                             '{"group": str, "x": int, "y": int, '
                             '"via": "fragment"|"keys"}: ' + json.dumps(pr))
    return probes


def fragment(group, x, y):
    return "group=" + urllib.parse.quote(group, safe="") + f"&x={x}&y={y}"


def read_pos(b):
    """#probe-pos as {group, x, y} (strings) or None."""
    return b.evaluate(POS_JS)


def at(pos, group, x=None, y=None):
    """Whether pos is in group (and at x, y when given)."""
    if not pos or pos.get("group") != group:
        return False
    return x is None or (_int(pos.get("x")) == x and _int(pos.get("y")) == y)


def _int(s):
    try:
        return int(s)
    except (TypeError, ValueError):
        return None


def wait_pos(b, timeout, group, x=None, y=None):
    """Poll #probe-pos until it shows group (x, y); ProbeError on timeout."""
    deadline = time.monotonic() + timeout
    while True:
        pos = read_pos(b)
        if at(pos, group, x, y):
            return pos
        if time.monotonic() > deadline:
            want = group if x is None else f"{group} ({x}, {y})"
            raise ProbeError(f"#probe-pos did not reach {want} in {timeout}s;"
                             f" it shows {json.dumps(pos)}")
        time.sleep(0.05)


def via_fragment(b, probe, timeout):
    g, x, y = probe["group"], probe["x"], probe["y"]
    b.evaluate(SET_HASH_JS % json.dumps(fragment(g, x, y)))
    wait_pos(b, timeout, g, x, y)


def via_keys(b, probe, timeout):
    """Click the group's tab, then walk there with the arrow keys."""
    g, x, y = probe["group"], probe["x"], probe["y"]
    b.evaluate(CLICK_TAB_JS % json.dumps(g))
    pos = wait_pos(b, timeout, g)
    cx, cy = _int(pos["x"]), _int(pos["y"])
    if cx is None or cy is None:
        raise ProbeError(f"#probe-pos has no integer x/y: {json.dumps(pos)}")
    for dx, dy, n in ((1 if x > cx else -1, 0, abs(x - cx)),
                      (0, 1 if y > cy else -1, abs(y - cy))):
        for _ in range(n):
            b.press_key(KEY_FOR[dx, dy])
    wait_pos(b, timeout, g, x, y)


def screenshot(b, args):
    """Go to --shot-fragment (if any), let it paint, write the PNG."""
    if args.shot_fragment is not None:
        frag = args.shot_fragment.lstrip("#")
        b.evaluate(SET_HASH_JS % json.dumps(frag))
        q = urllib.parse.parse_qs(frag)
        g, x, y = (q.get(k, [None])[0] for k in ("group", "x", "y"))
        if g is not None and _int(x) is not None and _int(y) is not None:
            wait_pos(b, args.probe_timeout, g, _int(x), _int(y))
    b.evaluate(FRAME_JS)
    b.screenshot(args.screenshot)


def await_ready(b, timeout):
    """Wait for window.fbviewReady to resolve."""
    try:
        b.evaluate(READY_JS, timeout=timeout)
    except cdp.JSError as e:
        raise ProbeError(f"window.fbviewReady failed: {e}") from e
    except cdp.CDPTimeout as e:
        raise ProbeError(f"window.fbviewReady did not resolve in {timeout}s")\
            from e


def run(args, probes):
    url = "file://" + urllib.parse.quote(os.path.abspath(args.page))
    w, h = args.window
    with cdp.Browser(args.chromium, w, h, timeout=args.timeout) as b:
        b.navigate(url)
        await_ready(b, args.timeout)
        results = []
        for probe in probes:
            move = via_fragment if probe["via"] == "fragment" else via_keys
            move(b, probe, args.probe_timeout)
            results.append({"probe": probe,
                            "result": json.loads(b.evaluate(READ_JS))})
        title = b.evaluate("document.title")
        if args.screenshot:
            screenshot(b, args)
        return {"probes": results, "requests": b.requests(),
                "console_errors": b.console_errors(), "title": title}


def flat_lines(data):
    """OUT as KEY<TAB>VALUE lines: `request`, `console_error`, and per probe k
    `k.pos.x`, `k.hash`, `k.no_samples`, `k.file.NAME.value|stored`, `k.rule.RULE`,
    `k.sample.J.index|excluded|weight|classes|column.COL`, `k.padding.nearest|corners|text`."""
    def clean(v):
        return " ".join(str(v).split())
    out = [f"title\t{clean(data['title'])}"]
    out += [f"request\t{clean(u)}" for u in data["requests"]]
    out += [f"console_error\t{clean(m)}" for m in data["console_errors"]]
    for k, p in enumerate(data["probes"]):
        r = p["result"]
        for key, v in r["pos"].items():
            out.append(f"{k}.pos.{key}\t{clean(v)}")
        out.append(f"{k}.hash\t{clean(r['hash'])}")
        out.append(f"{k}.no_samples\t{str(r['no_samples_visible']).lower()}")
        for name, cell in r["probe"].items():
            out.append(f"{k}.file.{name}.value\t{clean(cell['value'])}")
            out.append(f"{k}.file.{name}.stored\t{clean(cell['stored'])}")
        for rule, v in r["rules"].items():
            out.append(f"{k}.rule.{rule}\t{clean(v)}")
        for j, sm in enumerate(r["samples"]):
            out.append(f"{k}.sample.{j}.index\t{clean(sm['index'])}")
            out.append(f"{k}.sample.{j}.excluded\t{clean(sm['excluded'])}")
            out.append(f"{k}.sample.{j}.classes\t{clean(' '.join(sm['classes']))}")
            if sm["weight"] is not None:
                out.append(f"{k}.sample.{j}.weight\t{clean(sm['weight'])}")
            for col, v in sm["columns"].items():
                out.append(f"{k}.sample.{j}.column.{col}\t{clean(v)}")
        for key, v in r["padding"].items():
            out.append(f"{k}.padding.{key}\t{clean(v)}")
    return "\n".join(out) + "\n"


def write_json(path, data, flat=False):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        if flat:
            f.write(flat_lines(data))
        else:
            json.dump(data, f, indent=1)
            f.write("\n")
    os.replace(tmp, path)


def main(argv=None):
    # SIGTERM unwinds like an exception, so Chromium is still cleaned up.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    args = parse_args(argv)
    try:
        probes = load_probes(args.probes)
    except UsageError as e:
        print(f"probe_page: {e}", file=sys.stderr)
        return 2
    try:
        out = run(args, probes)
    except (cdp.BrowserError, cdp.CDPError, ProbeError) as e:
        print(f"probe_page: {type(e).__name__}: {e}", file=sys.stderr)
        return 3
    write_json(args.out, out, args.flat)
    return 0


if __name__ == "__main__":
    sys.exit(main())

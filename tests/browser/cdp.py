"""Minimal Chrome DevTools Protocol client over --remote-debugging-pipe.

Standard library only. Chromium reads NUL-terminated JSON commands from its
fd 3 and writes NUL-terminated JSON responses and events to its fd 4.

    with Browser() as b:
        b.navigate("file:///tmp/page.html")
        print(b.evaluate("document.title"))
"""

import base64
import ctypes
import fcntl
import itertools
import json
import os
import select
import shutil
import signal
import string
import subprocess
import sys
import tempfile
import time

DEFAULT_TIMEOUT = 30.0
DEFAULT_CHROMIUM = "/usr/bin/chromium"

# Flags that keep Chromium from talking to the network on its own account
# (updates, sync, metrics, safe browsing, translation, ...).
QUIET_FLAGS = [
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--metrics-recording-only",
    "--no-pings",
    "--disable-default-apps",
    "--disable-extensions",
    "--disable-domain-reliability",
    "--disable-client-side-phishing-detection",
    "--disable-breakpad",
    "--safebrowsing-disable-auto-update",
    "--no-service-autorun",
    "--password-store=basic",
    "--disable-features=Translate,OptimizationHints,MediaRouter,"
    "DialMediaRouteProvider,AutofillServerCommunication,"
    "CertificateTransparencyComponentUpdater,InterestFeedContentSuggestions",
    "--mute-audio",
    "--force-color-profile=srgb",
]

# Some of Chromium's own requests (Google account check, an on-demand
# component install, network time) happen whatever the flags say. Offline
# mode sends every non-loopback request to a dead local proxy and resolves
# no host name, so nothing leaves the machine. Pages' requests still show
# as Network.requestWillBeSent, and then fail.
OFFLINE_FLAGS = [
    "--proxy-server=http://127.0.0.1:9",
    "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE localhost, "
    "EXCLUDE 127.0.0.1",
]

# Chromium log lines that say nothing useful on a headless server.
LOG_NOISE = ("ERROR:dbus/", ": [: ")


class BrowserError(Exception):
    """Chromium failed to start, died, or the protocol broke."""


class CDPTimeout(BrowserError):
    """A wait for a response or an event ran out of time."""


class CDPError(Exception):
    """Chromium answered a command with an error."""


class JSError(CDPError):
    """An evaluated expression threw (or its promise rejected)."""


# key -> (code, windowsVirtualKeyCode, text, needs Shift), US layout.
KEYS = {
    "ArrowLeft": ("ArrowLeft", 37, None, False),
    "ArrowUp": ("ArrowUp", 38, None, False),
    "ArrowRight": ("ArrowRight", 39, None, False),
    "ArrowDown": ("ArrowDown", 40, None, False),
    "Enter": ("Enter", 13, "\r", False),
    "Escape": ("Escape", 27, None, False),
    "Tab": ("Tab", 9, None, False),
    "Backspace": ("Backspace", 8, None, False),
    "Delete": ("Delete", 46, None, False),
    "Home": ("Home", 36, None, False),
    "End": ("End", 35, None, False),
    "PageUp": ("PageUp", 33, None, False),
    "PageDown": ("PageDown", 34, None, False),
    " ": ("Space", 32, " ", False),
    "[": ("BracketLeft", 219, "[", False),
    "]": ("BracketRight", 221, "]", False),
    "{": ("BracketLeft", 219, "{", True),
    "}": ("BracketRight", 221, "}", True),
    "-": ("Minus", 189, "-", False),
    "_": ("Minus", 189, "_", True),
    "=": ("Equal", 187, "=", False),
    "+": ("Equal", 187, "+", True),
}
KEYS.update({str(d): (f"Digit{d}", 48 + d, str(d), False) for d in range(10)})
KEYS.update({c: (f"Key{c.upper()}", ord(c.upper()), c, False)
             for c in string.ascii_lowercase})
KEYS.update({c: (f"Key{c}", ord(c), c, True) for c in string.ascii_uppercase})
SHIFT = 8  # CDP modifier bit


class Browser:
    """A headless Chromium driven over the DevTools pipe (context manager)."""

    def __init__(self, chromium=DEFAULT_CHROMIUM, width=1400, height=900,
                 timeout=DEFAULT_TIMEOUT, extra_args=(), open_page=True,
                 offline=True):
        self.chromium = chromium
        self.width, self.height = width, height
        self.timeout = timeout
        self.extra_args = list(extra_args)
        self.open_page = open_page
        self.offline = offline
        self.events = []        # every event received, in order
        self.session = None     # flattened session id of the page
        self.target_id = None
        self.tmpdir = None
        self.proc = None
        self._ids = itertools.count(1)
        self._pending = set()
        self._responses = {}
        self._buf = bytearray()
        self._to_chrome = self._from_chrome = None
        self._log = None

    # -- lifetime -----------------------------------------------------------

    def __enter__(self):
        try:
            self.start()
            if self.open_page:
                self.new_page()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc):
        self.close()

    def start(self):
        """Launch Chromium and check that the pipe answers."""
        self.tmpdir = tempfile.mkdtemp(prefix="cdp-chromium-")
        self._log = open(self.log_path, "wb")
        args = [self.chromium, "--headless=new", "--no-sandbox",
                "--disable-gpu", "--remote-debugging-pipe", "--no-first-run",
                "--no-default-browser-check",
                f"--user-data-dir={os.path.join(self.tmpdir, 'profile')}",
                f"--window-size={self.width},{self.height}",
                *QUIET_FLAGS, *(OFFLINE_FLAGS if self.offline else []),
                *self.extra_args, "about:blank"]
        self._spawn(args)
        self.send("Browser.getVersion")

    def _spawn(self, args):
        """Start Chromium (under the reaper) with the pipe on fds 3 and 4."""
        cmd_r, cmd_w = os.pipe()
        resp_r, resp_w = os.pipe()
        # Move the child's ends above 3 and 4 so the dup2s cannot clobber.
        child_r = fcntl.fcntl(cmd_r, fcntl.F_DUPFD_CLOEXEC, 10)
        child_w = fcntl.fcntl(resp_w, fcntl.F_DUPFD_CLOEXEC, 10)
        os.close(cmd_r)
        os.close(resp_w)

        def wire_fds():
            os.dup2(child_r, 3)
            os.dup2(child_w, 4)

        # Chromium runs under a small reaper process (see _reaper_main).
        args = [sys.executable, os.path.abspath(__file__), "--reap",
                self.tmpdir, *args]
        try:
            self.proc = subprocess.Popen(
                args, stdin=subprocess.DEVNULL, stdout=self._log,
                stderr=self._log, pass_fds=(3, 4), preexec_fn=wire_fds,
                start_new_session=True)
        except OSError as e:
            os.close(cmd_w)
            os.close(resp_r)
            raise BrowserError(f"cannot run {sys.executable}: {e}") from e
        finally:
            os.close(child_r)
            os.close(child_w)
        self._to_chrome, self._from_chrome = cmd_w, resp_r

    def close(self):
        """Close Chromium (politely, then by force) and remove the temp dir."""
        if self.proc is not None:
            if self.proc.poll() is None:
                try:
                    self.send("Browser.close", timeout=5)
                except (BrowserError, CDPError):
                    pass
            self._reap()
            self.proc = None
        for fd in (self._to_chrome, self._from_chrome):
            if fd is not None:
                os.close(fd)
        self._to_chrome = self._from_chrome = None
        if self._log:
            self._log.close()
            self._log = None
        if self.tmpdir:
            shutil.rmtree(self.tmpdir, ignore_errors=True)
            self.tmpdir = None

    def _reap(self):
        """Wait for the reaper; kill its process group if it hangs."""
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
            self.proc.wait()

    def _exit_code(self, wait=2):
        """Chromium's exit code, waiting a little for it; None if running."""
        try:
            return self.proc.wait(timeout=wait)
        except subprocess.TimeoutExpired:
            return None

    @property
    def log_path(self):
        return os.path.join(self.tmpdir, "chromium.log")

    def log_tail(self, lines=10):
        """Last lines of Chromium's stdout/stderr, without the D-Bus noise."""
        try:
            with open(self.log_path, "rb") as f:
                text = f.read()[-64000:].decode("utf-8", "replace")
        except (OSError, TypeError):
            return ""
        kept = [line for line in text.splitlines()
                if line.strip() and not any(n in line for n in LOG_NOISE)]
        return "\n".join(kept[-lines:])

    def _fail(self, cls, message):
        tail = self.log_tail()
        if tail:
            message += "\n--- chromium log tail ---\n" + tail
        return cls(message)

    # -- protocol -----------------------------------------------------------

    def send(self, method, params=None, session_id=None, timeout=None):
        """Send a command, wait for its response, return its result."""
        msg_id = next(self._ids)
        msg = {"id": msg_id, "method": method, "params": params or {}}
        if session_id:
            msg["sessionId"] = session_id
        self._write(json.dumps(msg).encode() + b"\0")
        self._pending.add(msg_id)
        deadline = self._deadline(timeout)
        try:
            while msg_id not in self._responses:
                self._pump(deadline, f"the response to {method}")
        finally:
            self._pending.discard(msg_id)
        resp = self._responses.pop(msg_id)
        if "error" in resp:
            err = resp["error"]
            detail = f" {err['data']}" if err.get("data") else ""
            raise CDPError(f"{method}: {err.get('message')} "
                           f"({err.get('code')}){detail}")
        return resp.get("result", {})

    def wait_for_event(self, method, predicate=None, session_id=None,
                       since=0, timeout=None):
        """Return the first event `method` at index >= since (in self.events)
        for which predicate(params) holds; read more until the timeout."""
        deadline = self._deadline(timeout)
        i = since
        while True:
            while i < len(self.events):
                ev = self.events[i]
                i += 1
                if (ev.get("method") == method
                        and (session_id is None
                             or ev.get("sessionId") == session_id)
                        and (predicate is None
                             or predicate(ev.get("params", {})))):
                    return ev
            self._pump(deadline, f"event {method}")

    def _deadline(self, timeout):
        return time.monotonic() + (self.timeout if timeout is None
                                   else timeout)

    def _write(self, data):
        if self._to_chrome is None:
            raise BrowserError("chromium is not running")
        try:
            while data:
                data = data[os.write(self._to_chrome, data):]
        except OSError as e:
            raise self._fail(BrowserError,
                             f"cannot write to chromium: {e}") from e

    def _pump(self, deadline, waiting_for):
        """Read one message and file it as a response or an event."""
        msg = json.loads(self._read_message(deadline, waiting_for))
        if "id" in msg:
            if msg["id"] in self._pending:
                self._responses[msg["id"]] = msg
        else:
            self.events.append(msg)

    def _read_message(self, deadline, waiting_for):
        while (end := self._buf.find(b"\0")) < 0:
            left = deadline - time.monotonic()
            if left <= 0:
                raise self._fail(CDPTimeout,
                                 f"timed out waiting for {waiting_for}")
            ready, _, _ = select.select([self._from_chrome], [], [], left)
            if not ready:
                continue
            chunk = os.read(self._from_chrome, 1 << 20)
            if not chunk:
                code = self._exit_code()
                raise self._fail(BrowserError,
                                 f"chromium closed the pipe (exit code {code})"
                                 f" while waiting for {waiting_for}")
            self._buf += chunk
        msg = bytes(self._buf[:end])
        del self._buf[:end + 1]
        return msg

    # -- page ---------------------------------------------------------------

    def new_page(self):
        """Open a page target, attach (flatten), enable its domains."""
        target = self.send("Target.createTarget", {"url": "about:blank"})
        self.target_id = target["targetId"]
        attached = self.send("Target.attachToTarget",
                             {"targetId": self.target_id, "flatten": True})
        self.session = attached["sessionId"]
        for domain in ("Page", "Runtime", "Network"):
            self.page_send(f"{domain}.enable")
        self.set_viewport(self.width, self.height)
        return self.session

    def page_send(self, method, params=None, timeout=None):
        """send() to the page session."""
        return self.send(method, params, self.session, timeout)

    def navigate(self, url, timeout=None):
        """Navigate and wait for Page.loadEventFired."""
        since = len(self.events)
        result = self.page_send("Page.navigate", {"url": url}, timeout)
        if result.get("errorText"):
            raise BrowserError(f"navigation to {url} failed: "
                               f"{result['errorText']}")
        self.wait_for_event("Page.loadEventFired", session_id=self.session,
                            since=since, timeout=timeout)

    def evaluate(self, expression, await_promise=True, timeout=None):
        """Evaluate in the page and return the value (by value)."""
        result = self.page_send("Runtime.evaluate", {
            "expression": expression, "awaitPromise": await_promise,
            "returnByValue": True, "userGesture": True}, timeout)
        details = result.get("exceptionDetails")
        if details:
            raise JSError(_exception_text(details))
        return result.get("result", {}).get("value")

    def press_key(self, key, modifiers=0):
        """Press and release one key (named as KeyboardEvent.key is)."""
        if key not in KEYS:
            raise ValueError(f"press_key: unknown key {key!r}")
        code, vk, text, shift = KEYS[key]
        if shift:
            modifiers |= SHIFT
            self._key_event("rawKeyDown", "Shift", "ShiftLeft", 16, SHIFT,
                            location=1)
        self._key_event("keyDown" if text else "rawKeyDown", key, code, vk,
                        modifiers, text)
        self._key_event("keyUp", key, code, vk, modifiers)
        if shift:
            self._key_event("keyUp", "Shift", "ShiftLeft", 16, 0, location=1)

    def _key_event(self, type_, key, code, key_code, modifiers, text=None,
                   location=0):
        params = {"type": type_, "key": key, "code": code,
                  "windowsVirtualKeyCode": key_code,
                  "nativeVirtualKeyCode": key_code,
                  "modifiers": modifiers, "location": location}
        if text:
            params.update(text=text, unmodifiedText=text)
        self.page_send("Input.dispatchKeyEvent", params)

    def screenshot(self, path, clip=None):
        """Write a PNG of the viewport (or of clip {x, y, width, height})."""
        params = {"format": "png"}
        if clip:
            params["clip"] = {"scale": 1, **clip}
        data = base64.b64decode(
            self.page_send("Page.captureScreenshot", params)["data"])
        with open(path, "wb") as f:
            f.write(data)
        return data

    def set_viewport(self, width, height):
        """Emulate a width x height CSS-pixel viewport at scale 1."""
        self.page_send("Emulation.setDeviceMetricsOverride", {
            "width": width, "height": height, "deviceScaleFactor": 1,
            "mobile": False})

    # -- what was seen ------------------------------------------------------

    def requests(self):
        """URLs of every Network.requestWillBeSent so far."""
        return [e["params"]["request"]["url"] for e in self.events
                if e.get("method") == "Network.requestWillBeSent"]

    def console_errors(self):
        """Messages of uncaught exceptions and console.error calls."""
        out = []
        for e in self.events:
            p = e.get("params", {})
            if e.get("method") == "Runtime.exceptionThrown":
                out.append(_exception_text(p.get("exceptionDetails", {}),
                                           stack=False))
            elif (e.get("method") == "Runtime.consoleAPICalled"
                  and p.get("type") == "error"):
                out.append("console.error: " + " ".join(
                    _remote_text(a) for a in p.get("args", [])))
        return out


def _remote_text(obj):
    """Readable text of a Runtime.RemoteObject."""
    if "value" in obj:
        v = obj["value"]
        return v if isinstance(v, str) else json.dumps(v)
    props = obj.get("preview", {}).get("properties")
    if props and obj.get("subtype") != "error":
        inner = ", ".join(f"{p['name']}: {p.get('value')}" for p in props)
        return f"{obj.get('description', '')} {{{inner}}}".strip()
    return obj.get("description") or obj.get("unserializableValue") or \
        obj.get("type", "?")


def _exception_text(details, stack=True):
    """Readable text of Runtime.ExceptionDetails."""
    text = details.get("text", "exception")
    exc = details.get("exception")
    first, _, rest = (_remote_text(exc) if exc else "").partition("\n")
    if first not in text:
        text += " " + first
    if details.get("url"):
        text += f" ({details['url']}:{details.get('lineNumber', 0) + 1})"
    if stack and rest:
        text += "\n" + rest
    return text


# -- reaper -----------------------------------------------------------------
#
# Chromium leaves orphans (zygotes, the crashpad handler) that get reparented
# to PID 1, which may not reap them. So Chromium runs under this process: a
# child subreaper that adopts every orphan of the tree, and once Chromium's
# main process has exited kills and reaps whatever is left. If its own
# parent died meanwhile (so no close() will run), it removes the temp dir.

PR_SET_CHILD_SUBREAPER = 36


def _children():
    """Pids whose parent is this process (from /proc)."""
    me, kids = os.getpid(), []
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                with open(f"/proc/{name}/stat") as f:
                    stat = f.read()
            except OSError:
                continue
            if int(stat.rpartition(")")[2].split()[1]) == me:
                kids.append(int(name))
    return kids


def _reap_all():
    """Kill and reap every child until none is left."""
    while True:
        for pid in _children():
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        try:
            os.wait()
        except ChildProcessError:
            return


def _reaper_main(tmpdir, argv):
    """Run argv (Chromium, with our fds 3 and 4), reap the whole tree."""
    parent = os.getppid()
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    pid = os.fork()
    if pid == 0:
        try:
            os.execvp(argv[0], argv)
        except OSError as e:
            print(f"cdp reaper: cannot run {argv[0]}: {e}", file=sys.stderr)
        os._exit(127)
    os.close(3)  # only Chromium may hold the pipe, so its exit means EOF
    os.close(4)
    while True:
        done, status = os.wait()
        if done == pid:
            break
    _reap_all()
    if os.getppid() != parent:
        shutil.rmtree(tmpdir, ignore_errors=True)
    code = os.waitstatus_to_exitcode(status)
    return code if code >= 0 else 128 - code


if __name__ == "__main__" and sys.argv[1:2] == ["--reap"]:
    sys.exit(_reaper_main(sys.argv[2], sys.argv[3:]))

#!/usr/bin/env python3
"""The monitor page in headless Chromium, against a live capture.

The serial emulator streams a sensor at rest with a frame counter and
drops frames (gaps); graphs/serial_static.pbtxt captures it with
`--monitor`. The test drives Debian's chromium through chromedriver (the
W3C WebDriver protocol, spoken here with urllib: no extra package) and
checks, through the page's DOM, that the stream names, the sample counts
and the injected gaps are shown and agree with the server's own figures.
Meanwhile a second browser on a throttled link, a reload, a browser that
is closed, a third that opens late and a raw WebSocket client that reads
a few hundred bytes a second must leave the capture unaffected: it ends
normally with every frame the emulator sent, less exactly the dropped ones.

usage: browser_test.py --build BUILD --source SOURCE [--screenshot PNG]
Exit 0: passed, or skipped (said as GoogleTest says it, for ctest) where
chromium or chromedriver is not installed.
"""
import argparse
import base64
import json
import os
import re
import socket
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request

FRAMES = 2400          # 24 s at 100 Hz
DROP_EVERY = 400       # frames 400, 800, ... are never sent: 6 gaps of one sample


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(what, check, timeout=30.0, every=0.2):
    deadline = time.monotonic() + timeout
    last = None
    while time.monotonic() < deadline:
        try:
            last = check()
            if last:
                return last
        except Exception as e:  # the page may be between two renders
            last = e
        time.sleep(every)
    raise AssertionError(f"timed out waiting for {what} (last: {last!r})")


class WebDriver:
    """The few WebDriver commands the test needs."""

    def __init__(self, chromedriver, log):
        self.port = free_port()
        self.process = subprocess.Popen([chromedriver, f"--port={self.port}"],
                                        stdout=log, stderr=subprocess.STDOUT)
        wait_for("chromedriver", lambda: self.call("GET", "/status")["value"]["ready"])

    def call(self, method, path, body=None):
        data = None if body is None else json.dumps(body).encode()
        request = urllib.request.Request(f"http://127.0.0.1:{self.port}{path}", data=data,
                                         method=method,
                                         headers={"Content-Type": "application/json"})
        with urllib.request.urlopen(request, timeout=60) as response:
            return json.loads(response.read())

    def session(self):
        caps = {"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {"binary": "/usr/bin/chromium", "args": [
                "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1500,1250", "--hide-scrollbars"]}}}}
        return Browser(self, self.call("POST", "/session", caps)["value"]["sessionId"])

    def close(self):
        self.process.terminate()
        self.process.wait(timeout=10)


class Browser:
    def __init__(self, driver, session_id):
        self.driver, self.base = driver, f"/session/{session_id}"

    def cmd(self, method, path="", body=None):
        return self.driver.call(method, self.base + path, body)["value"]

    def open(self, url):
        self.cmd("POST", "/url", {"url": url})

    def run(self, script):
        return self.cmd("POST", "/execute/sync", {"script": script, "args": []})

    def throttle(self, latency_ms, bytes_per_second):
        self.cmd("POST", "/chromium/network_conditions", {"network_conditions": {
            "offline": False, "latency": latency_ms,
            "download_throughput": bytes_per_second, "upload_throughput": bytes_per_second}})

    def screenshot(self, path):
        with open(path, "wb") as f:
            f.write(base64.b64decode(self.cmd("GET", "/screenshot")))

    def quit(self):
        self.cmd("DELETE")


# What the page shows, read from its DOM (not from its script's variables).
READ_PAGE = """
const cards = [...document.querySelectorAll('#streams section.card')];
return {
  status: document.getElementById('status').textContent,
  streams: cards.map(c => ({
    name: c.dataset.stream,
    samples: Number((c.querySelector('td.samples') || {}).textContent),
    gaps: (c.querySelector('td.gaps') || {}).textContent || '',
    ranges: (c.querySelector('td.gap-ranges') || {}).textContent || '',
    traces: c.querySelectorAll('svg.trace polygon').length,
  })),
};
"""


def slow_reader(port, stop, received):
    """A WebSocket client on a slow link: reads 256 bytes every 0.25 s."""
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # before connect, to take effect
        s.connect(("127.0.0.1", port))
        s.sendall(b"GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\n"
                  b"Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                  b"Sec-WebSocket-Version: 13\r\n\r\n")
        head = b""
        while b"\r\n\r\n" not in head:  # the 101 answer, not counted
            chunk = s.recv(1)
            if not chunk:
                return
            head += chunk
        assert head.startswith(b"HTTP/1.1 101"), head
        while not stop.is_set():
            chunk = s.recv(256)
            if not chunk:
                return
            received[0] += len(chunk)  # WebSocket frames only
            time.sleep(0.25)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--screenshot", help="where to save the page (default: in the scratch folder)")
    args = parser.parse_args()
    chromedriver = "/usr/bin/chromedriver"
    if not (os.access("/usr/bin/chromium", os.X_OK) and os.access(chromedriver, os.X_OK)):
        print("browser_test.py: Skipped\nchromium and chromium-driver are not installed "
              "(scripts/setup.sh installs them)\n[  SKIPPED ] Monitor.browser")
        return 0

    work = tempfile.mkdtemp(prefix="driftflow_browser_")
    log = open(os.path.join(work, "log.txt"), "w")
    cli = os.path.join(args.build, "bin", "driftflow")
    emulator = subprocess.Popen(
        [os.path.join(args.build, "bin", "driftflow-serial-emulator"), "--link",
         os.path.join(work, "tty"), "--rate", "100", "--count", str(FRAMES), "--counter",
         "--drop-every", str(DROP_EVERY), "--linger-ms", "3000"],
        stdout=log, stderr=subprocess.STDOUT)
    wait_for("the emulator's device", lambda: os.path.exists(os.path.join(work, "tty")))
    graph_log = os.path.join(work, "graph.txt")
    graph = subprocess.Popen(
        [cli, "run", os.path.join(args.source, "graphs", "serial_static.pbtxt"),
         "--set", "source.device=" + os.path.join(work, "tty"), "--set", "source.columns=4",
         "--set", "source.counter_column=1", "--set", "source.read_timeout_ms=2000",
         "--out", os.path.join(work, "out"), "--monitor", "127.0.0.1:0"],
        stdout=open(graph_log, "w"), stderr=subprocess.STDOUT)
    driver = None
    stop = threading.Event()
    try:
        line = wait_for("the monitor's address",
                        lambda: re.search(r"monitor: open (http://\S+)", open(graph_log).read()))
        url = line.group(1)
        port = int(re.search(r":(\d+)/", url).group(1))
        driver = WebDriver(chromedriver, log)

        received = [0]
        reader = threading.Thread(target=slow_reader, args=(port, stop, received), daemon=True)
        reader.start()
        first = driver.session()
        throttled = driver.session()
        throttled.throttle(latency_ms=400, bytes_per_second=20_000)
        first.open(url)
        throttled.open(url)

        # The page shows the graph's streams, counts and the emulator's gaps.
        page = wait_for("a gap on the page", lambda: (lambda p: p if any(
            s["name"] == "accel" and s["samples"] > 0 and not s["gaps"].startswith("0 ")
            for s in p["streams"]) else None)(first.run(READ_PAGE)), timeout=40)
        with urllib.request.urlopen(url.rstrip("/") + "/snapshot.json") as r:
            server = json.loads(r.read())
        names = {s["name"] for s in page["streams"]}
        expected = {"accel", "centered", "identified", "filtered"}
        assert expected <= {s["name"] for s in server["streams"]} | names, (names, server["streams"])
        assert "accel" in names, names
        shown = next(s for s in page["streams"] if s["name"] == "accel")
        truth = next(s for s in server["streams"] if s["name"] == "accel")
        assert 0 < shown["samples"] <= truth["samples"], (shown, truth["samples"])
        gaps_shown = int(shown["gaps"].split()[0])
        assert 1 <= gaps_shown <= truth["gaps"]["count"], (shown["gaps"], truth["gaps"])
        # Each dropped frame is one missing sample; the page lists its index.
        assert re.search(r"\b\d+\b", shown["ranges"]), shown
        for text in shown["ranges"].split(", "):
            first_index = int(text.split("\u2013")[0])
            assert [first_index, first_index] in truth["gaps"]["recent"], (text, truth["gaps"])
        assert shown["traces"] >= 1, shown
        print(f"page: {page['status']}; accel {shown['samples']} samples, gaps {shown['gaps']}")

        # Reload, close one browser, open another: the page recovers each time.
        first.cmd("POST", "/refresh", {})
        wait_for("the page after a reload",
                 lambda: any(s["samples"] > shown["samples"] for s in first.run(READ_PAGE)["streams"]))
        throttled.quit()
        late = driver.session()
        late.open(url)
        wait_for("a late browser", lambda: late.run(READ_PAGE)["streams"])

        wait_for("the second gap", lambda: int(next(
            s for s in first.run(READ_PAGE)["streams"] if s["name"] == "accel")["gaps"].split()[0]) >= 2,
                 timeout=40)
        first.screenshot(os.path.join(work, "monitor_live.png"))

        code = graph.wait(timeout=120)
        text = open(graph_log).read()
        assert code == 0, f"the graph failed with {code}:\n{text}"
        # The page keeps the final figures and says the graph ended.
        final = wait_for("the end on the page",
                         lambda: (lambda p: p if "ended" in p["status"] else None)(first.run(READ_PAGE)),
                         timeout=10)
        shot = args.screenshot or os.path.join(work, "monitor.png")
        first.screenshot(shot)
        print(f"screenshots: {shot}, {os.path.join(work, 'monitor_live.png')}")
        served = re.search(r"\[monitor_\w+\] served (\d+) viewer", text)
        assert served and int(served.group(1)) >= 4, text

        # Nothing lost to the viewers: every frame from the first one the
        # capture read to the emulator's last is there, less exactly the
        # dropped ones, and the page lists the gaps where the source does.
        stats = json.load(open(os.path.join(work, "out", "serial_stats.json")))
        gap_index = [g["index"] for g in stats["gap_list"]]
        # The frames before the capture opened the port are not its to
        # count: it began at the frame that makes its last one the
        # emulator's last, and every gap sits at a multiple of DROP_EVERY.
        first_frame = FRAMES - stats["samples_out"] - stats["missing_samples"]
        assert 0 <= first_frame < FRAMES, stats
        assert all((first_frame + g) % DROP_EVERY == 0 for g in gap_index), (first_frame, gap_index)
        assert len(gap_index) == (FRAMES - 1) // DROP_EVERY - first_frame // DROP_EVERY, gap_index
        rows = open(os.path.join(work, "out", "capture.csv")).read().splitlines()
        assert len(rows) - 1 == stats["samples_out"], (len(rows), stats["samples_out"])
        accel = next(s for s in final["streams"] if s["name"] == "accel")
        assert accel["samples"] == stats["samples_out"], (accel, stats["samples_out"])
        assert accel["gaps"].startswith(f"{stats['gaps']} ({stats['missing_samples']} samples"), accel
        shown_ranges = [int(r) for r in accel["ranges"].split(", ")]
        assert shown_ranges == gap_index[-len(shown_ranges):], (shown_ranges, gap_index)
        assert received[0] > 0, "the slow client got nothing"
        print(f"capture: frames {first_frame}..{FRAMES - 1}: {stats['samples_out']} samples, "
              f"{stats['gaps']} gaps; slow client read {received[0]} bytes")
        first.quit()
        late.quit()
        return 0
    finally:
        stop.set()
        for p in (graph, emulator):
            if p.poll() is None:
                p.kill()
                p.wait()
        if driver:
            driver.close()
        print(f"logs: {work}")


if __name__ == "__main__":
    sys.exit(main())

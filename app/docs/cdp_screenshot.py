"""Screenshots a slow page (a wasm viewer) in headless Chromium: waits in
real time, then captures over the DevTools protocol.
    python cdp_screenshot.py URL OUT.png SECONDS WIDTH HEIGHT"""

import base64
import json
import os
import subprocess
import sys
import tempfile
import time
import urllib.request

import websocket

url, out, wait_s, width, height = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4], sys.argv[5]
port = 9333
profile = tempfile.mkdtemp()
chrome = subprocess.Popen([
    "chromium", "--headless", "--no-sandbox", "--enable-unsafe-swiftshader", "--disable-quic",
    "--no-first-run", "--disable-background-networking", "--disable-component-update",
    "--disable-sync", f"--user-data-dir={profile}", f"--window-size={width},{height}",
    "--remote-debugging-address=127.0.0.1", f"--remote-debugging-port={port}",
    f"--remote-allow-origins=http://127.0.0.1:{port}", url,
], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
try:
    for _ in range(60):
        try:
            pages = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json"))
            page = next(p for p in pages if p.get("type") == "page")
            break
        except Exception:
            time.sleep(0.5)
    time.sleep(wait_s)
    ws = websocket.create_connection(page["webSocketDebuggerUrl"], timeout=60, origin=f"http://127.0.0.1:{port}")
    ws.send(json.dumps({"id": 1, "method": "Page.captureScreenshot", "params": {"format": "png"}}))
    while True:
        reply = json.loads(ws.recv())
        if reply.get("id") == 1:
            break
    with open(out, "wb") as f:
        f.write(base64.b64decode(reply["result"]["data"]))
finally:
    chrome.kill()

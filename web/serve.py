#!/usr/bin/env python3
"""Serves a folder (web/dist) on 127.0.0.1 with the two headers that make
the page cross-origin isolated, which the worker's threads need:
Cross-Origin-Opener-Policy: same-origin and
Cross-Origin-Embedder-Policy: require-corp. --plain leaves them out (the
page then computes on one thread).

    python3 web/serve.py [--plain] [--dir web/dist] [PORT]
"""
import argparse
import functools
import http.server

ISOLATION = {
    "Cross-Origin-Opener-Policy": "same-origin",
    "Cross-Origin-Embedder-Policy": "require-corp",
}


class Handler(http.server.SimpleHTTPRequestHandler):
    isolate = True

    def end_headers(self):
        if self.isolate:
            for k, v in ISOLATION.items():
                self.send_header(k, v)
        super().end_headers()

    def log_message(self, format, *args):
        pass


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("port", nargs="?", type=int, default=8080)
    p.add_argument("--dir", default="web/dist")
    p.add_argument("--plain", action="store_true", help="without the isolation headers")
    a = p.parse_args()
    Handler.isolate = not a.plain
    handler = functools.partial(Handler, directory=a.dir)
    server = http.server.ThreadingHTTPServer(("127.0.0.1", a.port), handler)
    print(f"travlab: http://127.0.0.1:{a.port}/" + (" (not isolated: one thread)" if a.plain else ""), flush=True)
    server.serve_forever()


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Check (5): docker/nginx.conf is valid for Debian 12's nginx and proxies
to iomd as docs/operations.md describes.

  check_nginx.py SOURCE_DIR BIN_DIR

The config is copied into a temporary prefix with only its deployment
paths adapted (certificate, pid file, access log, listen ports, the
upstream address, temp directories); each adaptation must match, so the
check notices when nginx.conf changes shape. A self-signed certificate is
made with openssl. Then:
- `nginx -t` accepts the config;
- nginx runs in front of a real iomd (built binary, loopback, one token):
  TLS with the certificate, /readyz through HTTPS and plain HTTP, other
  plain-HTTP paths redirected to HTTPS, 401 without and 200 with the
  token, X-Request-ID passed through, a JPEG recall through the proxy, and
  a body over client_max_body_size refused by nginx with 413;
- client_max_body_size equals iomd's --max-body-mb default.
- docker/nginx-start writes the resolver nginx.conf includes from the
  first name server of resolv.conf (the engine's DNS), IPv6 in brackets;
- nginx looks iomd up per request: with a small DNS server on loopback
  answering "iomd", iomd is stopped and started again on another address
  (127.0.0.2, as a restarted container comes back), the DNS answer changes,
  and requests through nginx succeed again within the resolver's `valid`
  time plus a margin, with nginx left running.
Skipped (77) when nginx or openssl is not installed.
"""

import base64
import http.client
import json
import os
import re
import shutil
import signal
import socket
import ssl
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import deploy_common as dc  # noqa: E402


class Dns:
    """A DNS server on loopback UDP that answers A queries for one name
    with an address that can be changed, NXDOMAIN otherwise."""

    def __init__(self, name, address):
        self.name, self.address = name, address
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.2)
        self.port = self.sock.getsockname()[1]
        self.queries = 0
        self.stopped = False
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self):
        while not self.stopped:
            try:
                query, peer = self.sock.recvfrom(512)
            except socket.timeout:
                continue
            except OSError:
                return
            self.queries += 1
            answer = self._answer(query)
            if answer:
                self.sock.sendto(answer, peer)

    def _answer(self, q):
        if len(q) < 17:
            return None
        labels, i = [], 12
        while i < len(q) and q[i] != 0:
            labels.append(q[i + 1:i + 1 + q[i]].decode("ascii", "replace"))
            i += 1 + q[i]
        question = q[12:i + 5]
        qtype = int.from_bytes(q[i + 1:i + 3], "big")
        hit = ".".join(labels).lower() == self.name and qtype == 1
        flags = 0x8180 if hit else 0x8183  # response, RD, RA; NXDOMAIN
        head = q[:2] + flags.to_bytes(2, "big") + b"\x00\x01" + \
            (b"\x00\x01" if hit else b"\x00\x00") + b"\x00\x00\x00\x00"
        if not hit:
            return head + question
        rr = b"\xc0\x0c\x00\x01\x00\x01" + (1).to_bytes(4, "big") + b"\x00\x04" + \
            socket.inet_aton(self.address)
        return head + question + rr

    def stop(self):
        self.stopped = True
        self.thread.join(2)
        self.sock.close()


def resolver_file(f, source, tmp, dns_port):
    """Runs docker/nginx-start (without exec'ing nginx) on a resolv.conf in
    tmp; returns the resolver file it wrote for the given DNS port."""
    start = os.path.join(source, "docker", "nginx-start")
    out = os.path.join(tmp, "iom-resolver.conf")

    def run(resolv_text, extra_env=None):
        resolv = os.path.join(tmp, "resolv.conf")
        with open(resolv, "w", encoding="utf-8") as fh:
            fh.write(resolv_text)
        env = dict(os.environ, IOM_RESOLV_CONF=resolv, IOM_NGINX_RESOLVER_CONF=out,
                   **(extra_env or {}))
        env.pop("IOM_NGINX_RESOLVER", None) if not extra_env else None
        done = subprocess.run([start, "true"], env=env, capture_output=True,
                              text=True, check=False)
        with open(out, encoding="utf-8") as fh:
            return done.returncode, fh.read().strip()

    code, text = run("search example\nnameserver 127.0.0.11\nnameserver 10.0.0.2\n")
    f.check(code == 0 and text == "resolver 127.0.0.11 valid=5s ipv6=off;",
            f"nginx-start takes the first name server (the engine's): {text!r}")
    code, text = run("nameserver fd00::53\n")
    f.check(code == 0 and text == "resolver [fd00::53] valid=5s ipv6=off;",
            f"nginx-start brackets an IPv6 name server: {text!r}")
    code, text = run("", {"IOM_NGINX_RESOLVER": f"127.0.0.1:{dns_port}"})
    f.check(code == 0 and text == f"resolver 127.0.0.1:{dns_port} valid=5s ipv6=off;",
            f"IOM_NGINX_RESOLVER overrides resolv.conf: {text!r}")
    m = re.search(r"valid=(\d+)s", text)
    return out, int(m.group(1)) if m else 5


def adapt(f, text, tmp, ports, resolver_conf, upstream="iomd"):
    """nginx.conf (or nginx-fleet.conf, upstream "iomd-fleet") with its
    deployment paths and ports moved into tmp; `upstream` keeps its name."""
    temp_paths = "".join(
        f"  {name}_temp_path {tmp}/temp/{name};\n"
        for name in ("client_body", "proxy", "fastcgi", "uwsgi", "scgi"))
    rules = [
        (r"/etc/nginx/certs/", f"{tmp}/certs/"),
        (r"pid /run/nginx\.pid;", f"pid {tmp}/nginx.pid;"),
        (r"access_log /dev/stdout", f"access_log {tmp}/access.log"),
        (r"listen 80;", f"listen 127.0.0.1:{ports['http']};"),
        (r"listen 443 ssl;", f"listen 127.0.0.1:{ports['https']} ssl;"),
        (rf"default {upstream}:8080;", f"default {upstream}:{ports['iomd']};"),
        (r"include /etc/nginx/iom-resolver\.conf;", f"include {resolver_conf};"),
        (r"^http \{\n", "http {\n" + temp_paths),
    ]
    for pattern, replacement in rules:
        text, n = re.subn(pattern, replacement.replace("\\", "\\\\"), text,
                          flags=re.M)
        f.check(n >= 1, f"nginx.conf has `{pattern}` to adapt ({n}x)")
    return text


def request(port, method, path, headers=None, body=None, tls=None, raw_length=None):
    """(status, headers, body) over HTTP or HTTPS; status 0 on no answer."""
    try:
        if tls:
            conn = http.client.HTTPSConnection("localhost", port, timeout=15,
                                               context=tls)
        else:
            conn = http.client.HTTPConnection("127.0.0.1", port, timeout=15)
        if raw_length is not None:
            conn.putrequest(method, path)
            for k, v in (headers or {}).items():
                conn.putheader(k, v)
            conn.putheader("Content-Length", str(raw_length))
            conn.endheaders()
        else:
            conn.request(method, path, body=body, headers=headers or {})
        response = conn.getresponse()
        data = response.read()
        out = response.status, {k.lower(): v for k, v in response.getheaders()}, data
        conn.close()
        return out
    except (OSError, http.client.HTTPException):
        return 0, {}, b""


def main():
    source, bin_dir = (os.path.abspath(a) for a in sys.argv[1:3])
    nginx = shutil.which("nginx") or ("/usr/sbin/nginx" if os.access(
        "/usr/sbin/nginx", os.X_OK) else None)
    if not nginx:
        dc.skip("nginx is not installed (scripts/install-deps all)")
    if not shutil.which("openssl"):
        dc.skip("openssl is not installed")
    f = dc.Failures("check_nginx")
    with open(os.path.join(source, "docker", "nginx.conf"), encoding="utf-8") as fh:
        conf = fh.read()

    # client_max_body_size matches iomd's body cap.
    printed = subprocess.run([os.path.join(bin_dir, "iomd"), "--print-config"],
                             capture_output=True, text=True, check=False).stdout
    m_iomd = re.search(r"^max-body-mb = (\d+)", printed, re.M)
    m_ngx = re.search(r"client_max_body_size (\d+)m;", conf)
    f.check(bool(m_iomd and m_ngx and m_iomd.group(1) == m_ngx.group(1)),
            f"client_max_body_size ({m_ngx and m_ngx.group(1)}m) equals iomd's "
            f"max-body-mb ({m_iomd and m_iomd.group(1)})")

    with tempfile.TemporaryDirectory(prefix="iom-nginx-") as tmp:
        os.makedirs(os.path.join(tmp, "certs"))
        os.makedirs(os.path.join(tmp, "temp"))
        crt, key = (os.path.join(tmp, "certs", n) for n in ("tls.crt", "tls.key"))
        made = subprocess.run(
            ["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "2",
             "-subj", "/CN=localhost", "-addext",
             "subjectAltName=DNS:localhost,IP:127.0.0.1", "-keyout", key, "-out", crt],
            capture_output=True, text=True, check=False)
        if not f.check(made.returncode == 0, "openssl made a self-signed certificate"):
            f.finish()
        ports = {"http": dc.free_port(), "https": dc.free_port(), "iomd": dc.free_port()}
        dns = Dns("iomd", "127.0.0.1")
        resolver_conf, valid_s = resolver_file(f, source, tmp, dns.port)
        conf_path = os.path.join(tmp, "nginx.conf")
        with open(conf_path, "w", encoding="utf-8") as fh:
            fh.write(adapt(f, conf, tmp, ports, resolver_conf))
        nginx_argv = [nginx, "-p", tmp + "/", "-c", conf_path, "-e", "stderr"]
        test = subprocess.run(nginx_argv + ["-t"], capture_output=True, text=True,
                              check=False)
        f.check(test.returncode == 0,
                f"nginx -t accepts docker/nginx.conf: {test.stderr.strip()[-400:]}")
        if test.returncode != 0:
            f.finish()

        token = "deploy-check-token"
        env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": tmp,
               "IOM_LISTEN": f"127.0.0.1:{ports['iomd']}",
               "IOM_DATA_DIR": os.path.join(tmp, "data"),
               "IOM_TOKENS": f"deploy:write:{token}", "IOM_LOG_LEVEL": "warn"}
        for k in ("ASAN_OPTIONS", "UBSAN_OPTIONS", "LSAN_OPTIONS"):
            if k in os.environ:
                env[k] = os.environ[k]
        iomd_log = open(os.path.join(tmp, "iomd.log"), "w", encoding="utf-8")
        iomd = subprocess.Popen([os.path.join(bin_dir, "iomd")], env=env,
                                stdout=iomd_log, stderr=subprocess.STDOUT)
        ngx_log = open(os.path.join(tmp, "nginx.log"), "w", encoding="utf-8")
        proxy = None
        try:
            ready = dc.wait_for(lambda: iomd.poll() is not None or dc.http_get(
                f"http://127.0.0.1:{ports['iomd']}/readyz")[0] == 200, 90)
            f.check(ready and iomd.poll() is None, "iomd is ready behind the proxy")
            proxy = subprocess.Popen(nginx_argv + ["-g", "daemon off;"],
                                     stdout=ngx_log, stderr=subprocess.STDOUT)

            def listening():
                with socket.socket() as s:
                    return s.connect_ex(("127.0.0.1", ports["https"])) == 0
            f.check(dc.wait_for(lambda: proxy.poll() is not None or listening(), 15)
                    and proxy.poll() is None, "nginx runs with the config")

            tls = ssl.create_default_context(cafile=crt)
            https = ports["https"]
            status, headers, _ = request(https, "GET", "/readyz", tls=tls)
            f.check(status == 200, f"HTTPS /readyz through nginx: {status} "
                    "(the certificate verifies)")
            status, _, _ = request(ports["http"], "GET", "/readyz")
            f.check(status == 200, f"plain HTTP /readyz (load balancers): {status}")
            status, headers, _ = request(ports["http"], "GET", "/v1/tasks")
            f.check(status == 308 and headers.get("location", "").startswith("https://"),
                    f"plain HTTP API paths redirect to HTTPS: {status} "
                    f"{headers.get('location')}")
            status, headers, _ = request(https, "GET", "/v1/tasks", tls=tls)
            f.check(status == 401 and "www-authenticate" in headers,
                    f"no token: iomd's 401 comes through ({status})")
            auth = {"Authorization": f"Bearer {token}",
                    "X-Request-ID": "deploy-check-1"}
            status, headers, body = request(https, "GET", "/v1/tasks", auth, tls=tls)
            f.check(status == 200 and b"microwave" in body,
                    f"with the token: /v1/tasks {status}")
            f.check(headers.get("x-request-id") == "deploy-check-1",
                    f"X-Request-ID passes through ({headers.get('x-request-id')})")
            status, headers, _ = request(https, "GET", "/v1/version",
                                         {"Authorization": f"Bearer {token}"}, tls=tls)
            f.check(status == 200 and re.fullmatch(r"[0-9a-f]{32}",
                                                    headers.get("x-request-id", "")),
                    f"without one, nginx's $request_id reaches iomd "
                    f"({headers.get('x-request-id')})")
            image_path = os.path.join(source, "tests", "data", "coil", "obj10__0.png")
            if os.path.exists(image_path):
                with open(image_path, "rb") as fh:
                    image = base64.b64encode(fh.read()).decode()
                body = json.dumps({"task": "microwave", "image": {"data": image}})
                status, _, answer = request(
                    https, "POST", "/v1/recall",
                    dict(auth, **{"Content-Type": "application/json"}),
                    body=body.encode(), tls=tls)
                f.check(status == 200 and b'"recall_id"' in answer,
                        f"a recall (image body) through nginx: {status}")
            limit = int(m_ngx.group(1)) << 20 if m_ngx else 64 << 20
            status, _, _ = request(https, "POST", "/v1/recall",
                                   dict(auth, **{"Content-Type": "application/json"}),
                                   tls=tls, raw_length=limit + 1)
            f.check(status == 413, f"a body over client_max_body_size: {status}")

            # iomd comes back on another address: nginx follows the DNS.
            f.check(dns.queries > 0, f"nginx looked iomd up by name ({dns.queries} queries)")
            iomd.send_signal(signal.SIGTERM)
            f.check(iomd.wait(30) == 0, "the first iomd stopped")
            env["IOM_LISTEN"] = f"127.0.0.2:{ports['iomd']}"
            iomd = subprocess.Popen([os.path.join(bin_dir, "iomd")], env=env,
                                    stdout=iomd_log, stderr=subprocess.STDOUT)
            f.check(dc.wait_for(lambda: iomd.poll() is not None or dc.http_get(
                f"http://127.0.0.2:{ports['iomd']}/readyz")[0] == 200, 90)
                and iomd.poll() is None, "iomd is ready again on 127.0.0.2")
            dns.address = "127.0.0.2"
            moved = time.monotonic()
            def reached():
                return request(https, "GET", "/v1/tasks", auth, tls=tls)[0] == 200
            f.check(dc.wait_for(reached, valid_s + 10, 0.5) and proxy.poll() is None,
                    f"nginx (not restarted) reaches iomd at its new address "
                    f"after {time.monotonic() - moved:.1f}s (resolver valid={valid_s}s)")
        finally:
            if proxy is not None:
                proxy.send_signal(signal.SIGQUIT)
                try:
                    proxy.wait(15)
                except subprocess.TimeoutExpired:
                    proxy.kill()
                    proxy.wait()
            iomd.send_signal(signal.SIGTERM)
            try:
                f.check(iomd.wait(30) == 0, "iomd stopped cleanly")
            except subprocess.TimeoutExpired:
                iomd.kill()
                iomd.wait()
                f.fail("iomd stopped cleanly")
            iomd_log.close()
            ngx_log.close()
            dns.stop()
            if f.items:
                for name in ("nginx.log", "iomd.log", "access.log"):
                    path = os.path.join(tmp, name)
                    if os.path.exists(path):
                        with open(path, encoding="utf-8", errors="replace") as fh:
                            print(f"---- {name} ----\n{fh.read()[-2000:]}")
    f.finish()


if __name__ == "__main__":
    main()

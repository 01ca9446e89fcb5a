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

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import deploy_common as dc  # noqa: E402


def adapt(f, text, tmp, ports):
    temp_paths = "".join(
        f"  {name}_temp_path {tmp}/temp/{name};\n"
        for name in ("client_body", "proxy", "fastcgi", "uwsgi", "scgi"))
    rules = [
        (r"/etc/nginx/certs/", f"{tmp}/certs/"),
        (r"pid /run/nginx\.pid;", f"pid {tmp}/nginx.pid;"),
        (r"access_log /dev/stdout", f"access_log {tmp}/access.log"),
        (r"listen 80;", f"listen 127.0.0.1:{ports['http']};"),
        (r"listen 443 ssl;", f"listen 127.0.0.1:{ports['https']} ssl;"),
        (r"server iomd:8080;", f"server 127.0.0.1:{ports['iomd']};"),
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
        conf_path = os.path.join(tmp, "nginx.conf")
        with open(conf_path, "w", encoding="utf-8") as fh:
            fh.write(adapt(f, conf, tmp, ports))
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
            if f.items:
                for name in ("nginx.log", "iomd.log", "access.log"):
                    path = os.path.join(tmp, name)
                    if os.path.exists(path):
                        with open(path, encoding="utf-8", errors="replace") as fh:
                            print(f"---- {name} ----\n{fh.read()[-2000:]}")
    f.finish()


if __name__ == "__main__":
    main()

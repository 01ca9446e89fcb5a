#!/usr/bin/env python3
"""Check (7): the fleet profile run for real on loopback: one PostgreSQL,
two iomd replicas on it, nginx with docker/nginx-fleet.conf in front.

  check_fleet.py SOURCE_DIR BIN_DIR

- a throwaway PostgreSQL 15 cluster (server/store/pg/test/pg_cluster.sh:
  initdb in /tmp, a unix socket only, stopped and deleted afterwards);
- replica A on 127.0.0.2 and replica B on 127.0.0.3 (the same port, as two
  containers), both with IOM_DATABASE_URL naming that cluster;
- nginx-fleet.conf adapted as check_nginx.py adapts nginx.conf, its resolver
  a small DNS server answering the replicas' alias "iomd-fleet" with both
  addresses, as the engine's DNS does;
- an encounter posted through A (a real image, a new instance) is readable
  through B and through nginx: GET /v1/encounters/{id}, and the instance
  with its procedure through /v1/instances and /v1/instances/{id};
  encounters through B naming A's object_key, or the recall_id of a recall
  through A, are filed under that instance;
- nginx spreads encounters over both replicas (each one's /v1/overview
  counts some);
- the fault: `kill -9` of A while three clients stream encounters through
  nginx. Requests keep being acknowledged (through B) after the kill; every
  acknowledged (201) encounter is readable from B, with its idempotency key;
  the posts that got no 201 are posted again to B with their keys (stored
  once either way: 201, or 200 "replayed"), and the instance then counts
  exactly one encounter per key;
- A started again on its data directory (as the restart policy does) is
  ready, reads what B stored meanwhile, and recalls the instance from the
  image it was learnt from (its index replayed from PostgreSQL after the
  kill).
Exit 77 only when nginx is not installed. Missing PostgreSQL binaries, or a
cluster that does not start, fail (pg_cluster.sh exits 1).
IOM_FLEET_PORT_BASE, when set, picks the three TCP ports from there.
"""

import base64
import http.client
import json
import os
import shutil
import signal
import socket
import ssl
import subprocess
import sys
import tempfile
import threading

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import deploy_common as dc  # noqa: E402
import check_nginx as cn  # noqa: E402

TOKEN = "fleet-check-token"
ALIAS = "iomd-fleet"
REPLICA_HOSTS = {"a": "127.0.0.2", "b": "127.0.0.3"}
STREAM_CLIENTS = 3
BEFORE_KILL = 12   # acknowledged encounters before A is killed
AFTER_KILL = 18    # and after it (all through B)


class FleetDns(cn.Dns):
    """cn.Dns answering one name with several A records."""

    def __init__(self, name, addresses):
        self.addresses = list(addresses)
        super().__init__(name, addresses[0])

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
        count = len(self.addresses) if hit else 0
        flags = 0x8180 if hit else 0x8183
        head = q[:2] + flags.to_bytes(2, "big") + b"\x00\x01" + \
            count.to_bytes(2, "big") + b"\x00\x00\x00\x00"
        answers = b"".join(
            b"\xc0\x0c\x00\x01\x00\x01" + (1).to_bytes(4, "big") + b"\x00\x04" +
            socket.inet_aton(a) for a in (self.addresses if hit else []))
        return head + question + answers


def ports():
    base = os.environ.get("IOM_FLEET_PORT_BASE")
    if base:
        return {"http": int(base), "https": int(base) + 1, "iomd": int(base) + 2}
    return {"http": dc.free_port(), "https": dc.free_port(), "iomd": dc.free_port()}


class Fleet:
    """The processes of one run; stop() ends all of them."""

    def __init__(self, source, bin_dir, tmp, port):
        self.source, self.bin_dir, self.tmp, self.port = source, bin_dir, tmp, port
        self.state = os.path.join(tmp, "pg")
        self.cluster = os.path.join(source, "server", "store", "pg", "test",
                                    "pg_cluster.sh")
        self.replicas, self.nginx, self.dns, self.url = {}, None, None, None

    def start_cluster(self, f):
        run = subprocess.run([self.cluster, "start", self.state],
                             capture_output=True, text=True, check=False)
        ok = f.check(run.returncode == 0,
                     f"a throwaway PostgreSQL cluster starts (pg_cluster.sh): "
                     f"{(run.stdout + run.stderr).strip()[-300:]}")
        if ok:
            with open(os.path.join(self.state, "url"), encoding="utf-8") as fh:
                self.url = fh.read().strip()
        return ok

    def start_replica(self, name):
        env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": self.tmp,
               "IOM_LISTEN": f"{REPLICA_HOSTS[name]}:{self.port}",
               "IOM_DATA_DIR": os.path.join(self.tmp, f"data-{name}"),
               "IOM_DATABASE_URL": self.url,
               "IOM_TOKENS": f"fleet:admin:{TOKEN}", "IOM_LOG_LEVEL": "info"}
        for k in ("ASAN_OPTIONS", "UBSAN_OPTIONS", "LSAN_OPTIONS", "TSAN_OPTIONS"):
            if k in os.environ:
                env[k] = os.environ[k]
        log = open(os.path.join(self.tmp, f"iomd-{name}.log"), "a", encoding="utf-8")
        self.replicas[name] = subprocess.Popen(
            [os.path.join(self.bin_dir, "iomd")], env=env, stdout=log,
            stderr=subprocess.STDOUT)
        return self.replicas[name]

    def ready(self, name):
        proc = self.replicas[name]
        url = f"http://{REPLICA_HOSTS[name]}:{self.port}/readyz"
        return dc.wait_for(lambda: proc.poll() is not None or
                           dc.http_get(url)[0] == 200, 90) and proc.poll() is None

    def stop(self):
        for proc in [self.nginx] + list(self.replicas.values()):
            if proc is not None and proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
                try:
                    proc.wait(30)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()
        if self.dns:
            self.dns.stop()
        subprocess.run([self.cluster, "stop", self.state], capture_output=True,
                       check=False)

    def logs(self):
        for name in sorted(os.listdir(self.tmp)):
            if name.endswith(".log"):
                with open(os.path.join(self.tmp, name), encoding="utf-8",
                          errors="replace") as fh:
                    tail = fh.read()[-1500:]
                print(f"--- {name} (tail)\n{tail}")


def call(base, method, path, body=None, tls=None, headers=None):
    """(status, parsed JSON or None) against http://host:port or nginx."""
    host, port = base
    head = {"Authorization": f"Bearer {TOKEN}", **(headers or {})}
    data = None
    if body is not None:
        data = json.dumps(body).encode()
        head["Content-Type"] = "application/json"
    if tls is None:
        status, _, raw = request_plain(host, port, method, path, head, data)
    else:
        status, _, raw = cn.request(port, method, path, head, data, tls=tls)
    try:
        return status, json.loads(raw) if raw else None
    except ValueError:
        return status, None


def request_plain(host, port, method, path, headers, body):
    """cn.request over plain HTTP to a given address (a replica)."""
    try:
        conn = http.client.HTTPConnection(host, port, timeout=15)
        conn.request(method, path, body=body, headers=headers)
        response = conn.getresponse()
        out = response.status, dict(response.getheaders()), response.read()
        conn.close()
        return out
    except (OSError, http.client.HTTPException):
        return 0, {}, b""


def encounter(instance_id, key):
    return {"task": "microwave", "success": True, "instance_id": instance_id,
            "idempotency_key": key, "robot_id": "fleet-check",
            "operations": [{"op": "release-latch", "outcome": "succeeded"},
                           {"op": "open-door", "outcome": "succeeded"}]}


def first_encounter(f, a, image):
    body = {"task": "microwave", "success": True, "object_key": "fleet-check-1",
            "idempotency_key": "fleet-first", "first_frame": {"data": image},
            "operations": [{"op": "open-door", "outcome": "failed"},
                           {"op": "release-latch", "outcome": "succeeded"},
                           {"op": "open-door", "outcome": "succeeded"}]}
    status, answer = call(a, "POST", "/v1/encounters", body)
    f.check(status == 201 and answer and answer.get("created_instance") and
            answer.get("procedure") == ["release-latch", "open-door"],
            f"an encounter posted through A makes an instance: {status} {answer}")
    return answer or {}


def readable_everywhere(f, first, b, nginx, tls):
    eid, iid = first.get("encounter_id"), first.get("instance_id")
    for label, base, ctx in (("B", b, None), ("nginx", nginx, tls)):
        status, enc = call(base, "GET", f"/v1/encounters/{eid}", tls=ctx)
        f.check(status == 200 and enc and enc.get("instance_id") == iid and
                enc.get("idempotency_key") == "fleet-first",
                f"A's encounter {eid} is readable through {label}: {status}")
        status, page = call(base, "GET", "/v1/instances?task=microwave", tls=ctx)
        found = [i for i in (page or {}).get("data", []) if i.get("instance_id") == iid]
        f.check(status == 200 and found and found[0].get("procedures", {}).get(
                    "microwave") == ["release-latch", "open-door"],
                f"A's instance {iid} and its procedure are listed through {label}")
        status, inst = call(base, "GET", f"/v1/instances/{iid}", tls=ctx)
        proc = ((inst or {}).get("procedures") or {}).get("microwave") or {}
        f.check(status == 200 and proc.get("procedure") == ["release-latch", "open-door"]
                and {"kind": "object_key", "value": "fleet-check-1"} in
                (inst or {}).get("explicit_keys", []),
                f"GET /v1/instances/{iid} through {label}: procedure and object key")


def filed_by_key(f, a, b, iid, image):
    """Encounters through B that name A's instance by its object_key, or by
    a recall made through A, are filed under it (looked up in the database,
    not in B's recognizer)."""
    body = {"task": "microwave", "success": True, "object_key": "fleet-check-1",
            "idempotency_key": "fleet-by-key", "operations": [
                {"op": "release-latch", "outcome": "succeeded"},
                {"op": "open-door", "outcome": "succeeded"}]}
    status, answer = call(b, "POST", "/v1/encounters", body)
    f.check(status == 201 and (answer or {}).get("instance_id") == iid and
            answer.get("resolved_by") == "object_key",
            f"an encounter through B naming A's object_key is filed under "
            f"instance {iid}: {status} {answer}")
    status, recall = call(a, "POST", "/v1/recall",
                          {"task": "microwave", "image": {"data": image}})
    f.check(status == 200 and (recall or {}).get("hit") and
            recall.get("instance_id") == iid, f"A recalls instance {iid}: {status}")
    body = dict(body, idempotency_key="fleet-by-recall",
                recall_id=(recall or {}).get("recall_id"))
    del body["object_key"]
    status, answer = call(b, "POST", "/v1/encounters", body)
    f.check(status == 201 and (answer or {}).get("instance_id") == iid and
            answer.get("resolved_by") == "recall",
            f"an encounter through B with A's recall_id is filed under instance "
            f"{iid}: {status} {answer}")


class Stream:
    """Clients posting encounters through nginx until told to stop; records
    each key's answer."""

    def __init__(self, nginx, tls, instance_id):
        self.nginx, self.tls, self.iid = nginx, tls, instance_id
        self.lock = threading.Lock()
        self.acked, self.unacked, self.statuses = {}, [], {}
        self.killed = False
        self.acked_after_kill = 0
        self.stopping = threading.Event()
        self.threads = [threading.Thread(target=self._run, args=(n,), daemon=True)
                        for n in range(STREAM_CLIENTS)]

    def _run(self, n):
        seq = 0
        while not self.stopping.is_set():
            key = f"fleet-{n}-{seq}"
            seq += 1
            status, answer = call(self.nginx, "POST", "/v1/encounters",
                                  encounter(self.iid, key), tls=self.tls)
            with self.lock:
                self.statuses[status] = self.statuses.get(status, 0) + 1
                if status == 201 and answer and "encounter_id" in answer:
                    self.acked[key] = answer["encounter_id"]
                    self.acked_after_kill += self.killed
                else:
                    self.unacked.append(key)

    def count(self):
        with self.lock:
            return len(self.acked), self.acked_after_kill

    def start(self):
        for t in self.threads:
            t.start()

    def stop(self):
        self.stopping.set()
        for t in self.threads:
            t.join(30)


def counted(base):
    status, overview = call(base, "GET", "/v1/overview")
    return ((overview or {}).get("counters") or {}).get("encounters", 0) if status == 200 else -1


def kill_under_load(f, fleet, a, b, nginx, tls, iid):
    stream = Stream(nginx, tls, iid)
    before_a = counted(a)
    stream.start()
    f.check(dc.wait_for(lambda: stream.count()[0] >= BEFORE_KILL, 60),
            f"encounters stream in through nginx ({stream.count()[0]} acknowledged)")
    f.check(counted(a) > before_a, "replica A acknowledged some of them")
    fleet.replicas["a"].send_signal(signal.SIGKILL)
    with stream.lock:
        stream.killed = True
    fleet.replicas["a"].wait(10)
    f.check(dc.wait_for(lambda: stream.count()[1] >= AFTER_KILL, 60),
            f"after kill -9 of A, nginx keeps acknowledging through B "
            f"({stream.count()[1]} acknowledged since)")
    stream.stop()
    print(f"info  answers during the stream: {stream.statuses}")
    missing = []
    for key, eid in sorted(stream.acked.items()):
        status, enc = call(b, "GET", f"/v1/encounters/{eid}")
        if status != 200 or (enc or {}).get("idempotency_key") != key:
            missing.append((key, eid, status))
    f.check(not missing, f"every acknowledged encounter ({len(stream.acked)}) is "
            f"readable from B {missing[:5]}")
    replayed = []
    for key in stream.unacked:
        status, answer = call(b, "POST", "/v1/encounters", encounter(iid, key))
        if status not in (200, 201):
            replayed.append((key, status))
    f.check(not replayed, f"the {len(stream.unacked)} unacknowledged posts, sent "
            f"again to B with their keys, are stored {replayed[:5]}")
    total = 3 + len(stream.acked) + len(stream.unacked) + fleet.spread
    status, inst = call(b, "GET", f"/v1/instances/{iid}")
    f.check(status == 200 and (inst or {}).get("encounters") == total,
            f"the instance counts one encounter per key: "
            f"{(inst or {}).get('encounters')} == {total}")
    return stream.acked


def restart_a(f, fleet, a, iid, acked, image):
    """A comes back on its data directory and catches up from the database."""
    fleet.start_replica("a")
    if not f.check(fleet.ready("a"), "replica A is ready again after kill -9"):
        return
    unread = [k for k, eid in sorted(acked.items())
              if call(a, "GET", f"/v1/encounters/{eid}")[0] != 200]
    f.check(not unread, f"A reads the {len(acked)} encounters acknowledged while it "
            f"was down or before {unread[:5]}")
    status, answer = call(a, "POST", "/v1/recall",
                          {"task": "microwave", "image": {"data": image}})
    f.check(status == 200 and (answer or {}).get("hit") and
            answer.get("instance_id") == iid,
            f"A recalls instance {iid} from its image after the restart: {status} "
            f"{ {k: (answer or {}).get(k) for k in ('hit', 'instance_id', 'kind')} }")


def spread(f, fleet, a, b, nginx, tls, iid):
    """Encounters through nginx reach both replicas."""
    before = (counted(a), counted(b))
    statuses = [call(nginx, "POST", "/v1/encounters", encounter(iid, f"spread-{i}"),
                     tls=tls)[0] for i in range(20)]
    fleet.spread = statuses.count(201)
    after = (counted(a), counted(b))
    f.check(statuses.count(201) == 20, f"20 encounters through nginx: {statuses}")
    f.check(after[0] > before[0] and after[1] > before[1],
            f"nginx spreads them over both replicas (A {after[0] - before[0]}, "
            f"B {after[1] - before[1]})")


def start_nginx(f, fleet, nginx_bin, ports_):
    tmp, source = fleet.tmp, fleet.source
    os.makedirs(os.path.join(tmp, "certs"))
    os.makedirs(os.path.join(tmp, "temp"))
    crt, key = (os.path.join(tmp, "certs", n) for n in ("tls.crt", "tls.key"))
    made = subprocess.run(
        ["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "2",
         "-subj", "/CN=localhost", "-addext", "subjectAltName=DNS:localhost",
         "-keyout", key, "-out", crt], capture_output=True, text=True, check=False)
    if not f.check(made.returncode == 0, "openssl made a self-signed certificate"):
        return None
    fleet.dns = FleetDns(ALIAS, list(REPLICA_HOSTS.values()))
    resolver = os.path.join(tmp, "iom-resolver.conf")
    env = dict(os.environ, IOM_NGINX_RESOLVER=f"127.0.0.1:{fleet.dns.port}",
               IOM_NGINX_RESOLVER_CONF=resolver)
    subprocess.run([os.path.join(source, "docker", "nginx-start"), "true"], env=env,
                   capture_output=True, check=False)
    with open(os.path.join(source, "docker", "nginx-fleet.conf"), encoding="utf-8") as fh:
        conf = cn.adapt(f, fh.read(), tmp, ports_, resolver, upstream=ALIAS)
    path = os.path.join(tmp, "nginx.conf")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(conf)
    argv = [nginx_bin, "-p", tmp + "/", "-c", path, "-e", "stderr"]
    test = subprocess.run(argv + ["-t"], capture_output=True, text=True, check=False)
    if not f.check(test.returncode == 0, f"nginx -t accepts docker/nginx-fleet.conf "
                   f"{test.stderr.strip()[-300:]}"):
        return None
    log = open(os.path.join(tmp, "nginx.log"), "w", encoding="utf-8")
    fleet.nginx = subprocess.Popen(argv + ["-g", "daemon off;"], stdout=log,
                                   stderr=subprocess.STDOUT)
    tls = ssl.create_default_context(cafile=crt)
    up = dc.wait_for(lambda: fleet.nginx.poll() is not None or cn.request(
        ports_["https"], "GET", "/readyz", tls=tls)[0] == 200, 15)
    f.check(up and fleet.nginx.poll() is None, "HTTPS /readyz through nginx-fleet")
    return tls


def main():
    source, bin_dir = (os.path.abspath(a) for a in sys.argv[1:3])
    nginx_bin = shutil.which("nginx") or ("/usr/sbin/nginx" if os.access(
        "/usr/sbin/nginx", os.X_OK) else None)
    if not nginx_bin:
        dc.skip("nginx is not installed (scripts/install-deps all)")
    f = dc.Failures("check_fleet")
    ports_ = ports()
    with tempfile.TemporaryDirectory(prefix="iom-fleet-") as tmp:
        os.chmod(tmp, 0o755)  # nginx's workers (www-data) use temp/ in it
        fleet = Fleet(source, bin_dir, tmp, ports_["iomd"])
        fleet.spread = 0
        try:
            if not fleet.start_cluster(f):
                f.finish()
            for name in REPLICA_HOSTS:
                fleet.start_replica(name)
            for name in REPLICA_HOSTS:
                f.check(fleet.ready(name), f"replica {name.upper()} is ready on "
                        f"{REPLICA_HOSTS[name]} (PostgreSQL store)")
            a = (REPLICA_HOSTS["a"], ports_["iomd"])
            b = (REPLICA_HOSTS["b"], ports_["iomd"])
            tls = start_nginx(f, fleet, nginx_bin, ports_)
            if f.items:
                fleet.logs()
                f.finish()
            nginx = ("localhost", ports_["https"])
            with open(os.path.join(source, "tests", "data", "coil", "obj10__0.png"),
                      "rb") as fh:
                image = base64.b64encode(fh.read()).decode()
            first = first_encounter(f, a, image)
            readable_everywhere(f, first, b, nginx, tls)
            iid = first.get("instance_id")
            filed_by_key(f, a, b, iid, image)
            spread(f, fleet, a, b, nginx, tls, iid)
            acked = kill_under_load(f, fleet, a, b, nginx, tls, iid)
            restart_a(f, fleet, a, iid, acked, image)
            f.check(fleet.replicas["b"].poll() is None, "replica B is still running")
        finally:
            if f.items:
                fleet.logs()
            fleet.stop()
    f.finish()


if __name__ == "__main__":
    main()

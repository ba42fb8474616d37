#!/usr/bin/env python3
"""DDS Security and spoofing: `dener deploy` + `dener simproxy` with rogue participants.

usage: secure_loop.py DENER ROGUE LOOPBACK_XML WORKDIR PHASE [--sanitizers]
  secure  `dener keystore` makes a keystore (the domain's governance) with three enclaves:
          ground, proxy, observer (reads only). Secured deploy (ground) and simproxy (proxy)
          chase while four rogues (ROGUE, tests/dds/dds_rogue.c) spoof setpoints at 50 Hz, an
          emergency stop every second, and bad or future-stamped poses at 50 Hz, each as a
          ground station and as a proxy:
            none     no identity (an unsecured participant);
            foreign  a valid-looking identity from another keystore's CA;
            observer a valid identity whose honest permissions grant no publishing;
            forged   that valid identity with permissions (and governance) signed by a CA of
                     its own, granting every topic.
          Not one spoofed sample may be accepted: deploy rejects no pose and never sees an
          emergency stop, simproxy receives exactly the setpoints deploy sent and no stop, no
          rogue writer ever matches a reader, no rogue reads a sample of the secured nodes,
          and the honest observer cannot even create its
          writers (the permissions refuse them, naming the topic). The pursuers chase as
          unsecured (the distance falls, Release builds).
  flood   unsecured, the control: the same rogue, as a proxy only, floods every pursuer's pose
          topic at 50 Hz (NaN, 1e6 away, 10 s old, and plausible poses stamped 30 s ahead).
          Its samples do arrive (deploy rejects every one of them, and the rogue reads deploy's
          setpoints), yet every pursuer keeps
          chasing from take-off to the landing: no HOLD, no LAND, no spoofed pose accepted.
The policy is deploy_loop.py's fixture (WORKDIR/policy). --sanitizers: that policy is barely
trained and the distance is not checked.
"""
import json
import os
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from deploy_loop import Loop, expect, fail  # noqa: E402

PHASES = ["secure", "flood"]


class SecureLoop(Loop):
    def __init__(self, dener, rogue, loopback, policy, out, phase, learned):
        super().__init__(dener, loopback, policy, out, phase, learned)
        self.rogue = rogue

    def keystore(self, *args):
        cmd = [self.dener, "keystore"] + list(args) + ["--domain", str(self.domain)]
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
        print(f"$ {' '.join(cmd)} -> {p.returncode}")
        if p.returncode != 0:
            fail(f"dener keystore failed: {p.stdout}{p.stderr}")

    def make_keystores(self):
        import shutil
        ks, foreign = self.path("keystore"), self.path("foreign")
        for d in (ks, foreign):
            shutil.rmtree(d, ignore_errors=True)
        self.keystore("init", ks)
        for role in ("ground", "proxy", "observer"):
            self.keystore("create-enclave", ks, f"/dener/{role}", "--role", role)
        # Another CA: an identity that is not ours, and an "any" grant for our observer's name.
        self.keystore("init", foreign)
        self.keystore("create-enclave", foreign, "/dener/rogue", "--role", "any")
        self.keystore("create-enclave", foreign, "/dener/observer", "--role", "any")
        # Forged: our observer's real identity (certificate and key), with the foreign CA as its
        # permissions CA, and the foreign governance and grant, which that CA verifies.
        forged = self.path("forged")
        shutil.rmtree(forged, ignore_errors=True)
        os.makedirs(forged)
        real, fake = os.path.join(ks, "enclaves/dener/observer"), os.path.join(foreign, "enclaves/dener/observer")
        for name, src in (("identity_ca.cert.pem", real), ("cert.pem", real), ("key.pem", real),
                          ("permissions_ca.cert.pem", fake), ("governance.p7s", fake), ("permissions.p7s", fake)):
            shutil.copy(os.path.join(src, name), os.path.join(forged, name))
        enclave = lambda k, e: os.path.join(k, "enclaves/dener", e)  # noqa: E731
        return {"ground": enclave(ks, "ground"), "proxy": enclave(ks, "proxy"),
                "rogues": {"none": "-", "foreign": enclave(foreign, "rogue"), "observer": enclave(ks, "observer"),
                           "forged": forged}}

    def start_rogue(self, name, security, roles, duration):
        cmd = [self.rogue, str(self.domain), "file://" + self.loopback, security, roles, str(duration)] + self.names
        print("$ " + " ".join(cmd), flush=True)
        out = open(self.path(f"rogue_{name}.json"), "w")
        return subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, env=self.env())

    def rogue_report(self, name, proc):
        try:
            rc = proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
            fail(f"rogue {name} did not end")
        text = open(self.path(f"rogue_{name}.json")).read()
        expect(rc == 0, f"rogue {name} exited {rc}: {text}")
        lines = [ln for ln in text.splitlines() if ln.startswith("{")]
        expect(lines, f"rogue {name} printed no report: {text}")
        r = json.loads(lines[-1])
        print(f"rogue {name}: {json.dumps(r)}")
        return r

    def chase(self, dep_extra, sim_extra, rogues, seconds=10):
        sim, _ = self.start(self.simproxy_args(sim_extra + ["--duration", str(seconds + 6)]), self.env(), "simproxy")
        time.sleep(0.5)
        dep, _ = self.start(self.deploy_args(dep_extra + ["--duration", str(seconds)]), self.env(), "deploy")
        # Spoofing starts once deploy is flying: each rogue (security, roles, start, length) at
        # its start, in seconds from now.
        t0 = time.monotonic()
        procs = {}
        for name, (sec, roles, start, length) in sorted(rogues.items(), key=lambda kv: kv[1][2]):
            time.sleep(max(0.0, t0 + start - time.monotonic()))
            procs[name] = self.start_rogue(name, sec, roles, length)
        reports = {name: self.rogue_report(name, p) for name, p in procs.items()}
        self.finish(dep, None, 0, "deploy", timeout=seconds + 30)
        self.finish(sim, signal.SIGTERM, 143, "simproxy")
        return (json.load(open(self.path("deploy.json"))), json.load(open(self.path("simproxy.json"))), reports)

    def run_secure(self):
        keys = self.make_keystores()
        # One process per identity and role; the ground stations first, then the proxies, so that
        # rogues never match each other (a rogue proxy reads setpoints): any writer a rogue's
        # matches is a real node's reader.
        rogues = {f"{name}_{role}": (sec, role, 2.5 if role == "ground" else 6.0, 3.0)
                  for name, sec in keys["rogues"].items() for role in ("ground", "proxy")}
        dep, sim, reports = self.chase(["--security", keys["ground"]], ["--security", keys["proxy"]], rogues)
        # The honest observer's permissions grant no writer: neither node could be made.
        for role in ("ground", "proxy"):
            r = reports[f"observer_{role}"][role]
            expect(not r["created"] and "do not grant" in r["error"],
                   f"the observer's {role} node: {r} (its permissions must refuse its writers)")
        # The others ran and sent, but no secured reader ever matched their writers.
        for name in ("none", "foreign", "forged"):
            for role in ("ground", "proxy"):
                r = reports[f"{name}_{role}"][role]
                expect(r["created"] and r["published"] > 50, f"rogue {name} {role} did not run: {r}")
                expect(r["matched_max"] == 0, f"rogue {name} {role}'s writers matched {r['matched_max']} readers")
                expect(r["received"] == 0, f"rogue {name} {role} read {r['received']} samples of the secured nodes")
            expect(reports[f"{name}_ground"]["ground"]["estops"] >= 2, f"rogue {name} sent too few emergency stops")
        # Not one spoofed sample accepted.
        expect(dep["poses_rejected"] == 0, f"deploy rejected {dep['poses_rejected']} poses: spoofed ones arrived")
        expect(not dep["estop"]["engaged"] and dep["estop"]["t"] is None, f"deploy saw an emergency stop: {dep['estop']}")
        expect(sim["estop_t"] is None, f"simproxy saw an emergency stop at {sim['estop_t']}")
        sent = {d["name"]: sum(d["setpoints_sent"].values()) for d in dep["drones"] if d["role"] == "pursuer"}
        for d in sim["drones"]:
            if d["role"] == "pursuer":
                expect(d["setpoints"] <= sent[d["name"]],
                       f"{d['name']}: simproxy received {d['setpoints']} setpoints, deploy sent {sent[d['name']]}")
                expect(d["setpoints"] > 100, f"{d['name']}: only {d['setpoints']} setpoints reached simproxy")
        for d in dep["drones"]:
            if d["role"] == "pursuer":
                modes = [m["mode"] for m in d["modes"]]
                expect("CHASE" in modes and "HOLD" not in modes, f"{d['name']}: modes {modes}")
        self.check_distance_falls(sim)

    def run_flood(self):
        dep, sim, reports = self.chase([], [], {"flood": ("-", "proxy", 2.5, 7.0)})
        r = reports["flood"]["proxy"]
        expect(r["created"] and r["matched_max"] >= 1, f"the flooding rogue did not reach deploy: {r}")
        expect(r["received"] > 0, f"the flooding rogue read none of deploy's setpoints: {r}")
        # Its samples arrive, and deploy rejects every one of them (each of the four kinds), one by
        # one: 95% allows for those still in flight when deploy stopped reading.
        expect(dep["poses_rejected"] >= 0.95 * r["published"],
               f"deploy rejected {dep['poses_rejected']} of the flood's {r['published']} poses: some were accepted")
        expect(dep["poses_rejected"] <= r["published"], f"deploy rejected {dep['poses_rejected']} poses, "
               f"more than the flood's {r['published']}: real ones too")
        for d in dep["drones"]:
            if d["role"] != "pursuer":
                continue
            modes = [m["mode"] for m in d["modes"]]
            flown = modes[modes.index("CHASE"):] if "CHASE" in modes else []
            expect(flown[:2] == ["CHASE", "LAND"] and "HOLD" not in modes,
                   f"{d['name']}: modes {modes}: the flood interrupted the chase")
        # No spoofed pose was taken for real: simproxy's drones never went to (0.03, 0.03) at
        # deploy's command because of one (the chase goes on toward the evader).
        self.check_distance_falls(sim)


def main():
    args = [a for a in sys.argv[1:] if a != "--sanitizers"]
    sanitizers = len(args) != len(sys.argv) - 1
    if len(args) != 5 or args[4] not in PHASES:
        sys.exit(__doc__)
    dener, rogue, loopback, work, phase = args
    policy = os.path.join(work, "policy", "policy.safetensors")
    expect(os.path.exists(policy), f"{policy} missing: the dds.loop.train fixture must run first")
    out = os.path.join(work, "secure_" + phase)
    os.makedirs(out, exist_ok=True)
    SecureLoop(dener, rogue, loopback, policy, out, phase, learned=not sanitizers).run()


if __name__ == "__main__":
    main()

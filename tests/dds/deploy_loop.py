#!/usr/bin/env python3
"""`dener deploy` and `dener simproxy` as two processes talking Cyclone DDS on loopback only.

usage: deploy_loop.py DENER CONFIG LOOPBACK_XML WORKDIR PHASE [--sanitizers]
  train   (fixture) trains the pursuers' policy once: CONFIG with 5 pursuers, no obstacles,
          local observations, 2,500 episodes (5 s of CPU in Release)
  chase   native mode: the pursuers take off, chase a fleeing evader, and their mean distance
          to it falls; SIGINT makes deploy land every pursuer and exit 130, SIGTERM makes
          simproxy exit 143. Both take the loopback config through CYCLONEDDS_URI, with
          Cyclone's trace on, and the traces must show the loopback interface alone selected,
          multicast off and peers on 127.0.0.1 only.
  faults  native mode: cf2's poses stop (stale), cf3's turn NaN, then an emergency stop:
          cf3's poses are rejected and logged; cf2 and cf3 go CHASE -> HOLD -> LAND -> LANDED
          while the others keep chasing; the emergency stop turns every pursuer to ESTOP in the
          same tick and no chase setpoint reaches the proxy after it. --dds-config this time.
  rearm   native mode: cf2's poses stop for 3 s: it holds, lands and stays LANDED when they
          come back, until SIGUSR1 makes deploy take it off again (dener_deploy_takeoff).
  ros2    ros2 mode (rt/<name>/cmd_full_state, rt/<name>/pose): the distance falls; SIGTERM
          lands and exits 143 (deploy), SIGINT exits 130 (simproxy); both name the ROS 2 node
          they show as (ros_discovery_info).
  mocap   ros2 mode with --poses mocap on both sides: simproxy publishes one
          motion_capture_tracking NamedPoseArray on rt/poses per tick with every body, plus one
          deploy does not fly (named like cf1 with a 0 appended); cf2's body drops out of the
          frames (stale), cf3's turns NaN, then an emergency stop: the poses are accepted by
          name, the unknown body is ignored (cf1 sees none of its poses), cf2 and cf3 hold and
          land as in faults, cf3's poses are rejected, the stop stops everyone.
  clock   ros2 mode with --clock ros on both sides: simproxy publishes its simulated time on
          /clock (from 0, not the epoch) and stamps its poses with it, and pauses the
          simulation 4 s in for 1 s (--clock-freeze-after/--clock-freeze-for: nothing moves,
          /clock and the stamps stand still while the poses keep coming): deploy accepts the
          poses (under --clock system every one would be 1.7e9 s old), stamps its setpoints with
          /clock's time, and every pursuer holds during the pause (the poses grow old on the
          monotonic clock) and chases again once /clock moves.
  services  ros2 mode with --use-services on both sides: deploy takes off through /all/takeoff
          (no TAKEOFF setpoint streamed), chases with streamed setpoints, and at --duration calls
          /all/notify_setpoints_stop, then /all/land (no LAND setpoint streamed); simproxy took
          the three calls in that order, every pursuer took each (none was still streaming when
          the land came: it would have ignored it), the setpoints stopped before the land, and
          the drones are down with their motors off.
  services_estop  the same, with an emergency stop from simproxy after 4 s: deploy calls
          /all/emergency, which cuts every pursuer's motors; no landing call follows.
  services_fallback  --use-services against a simproxy that stops answering after 3 s
          (--services-silent-after): deploy's /all/notify_setpoints_stop at 4 s gets no reply
          within 0.25 s, so it streams the controller's landing instead (logged) before any
          drone's watchdog stops its motors, and every pursuer lands; no /all/land is called.
  services_refused  deploy --use-services against a simproxy without services: no server of
          /all/takeoff is matched within 2 s, so nothing takes off (no setpoint at all) and deploy
          exits 1 saying so.
  evader_policy  simproxy alone with the evader driven by the trained policy (its own
          observation, through a dener_world): the evader moves, within its world's max speed.
--sanitizers (ASan/UBSan builds, where the training takes minutes): the fixture trains 100
episodes (a few seconds) only, so the pursuers do not chase, and the checks that need a trained policy (the
distance falls) are left out; everything else - the modes, the faults, the emergency stop, the
signal exits, loopback only - is checked as in Release, under the sanitizers.
Every run locks a DDS domain of its own (1 .. 99) and tags its drone names with the PID and the
phase, so concurrent test runs never see each other's topics.
"""
import json
import os
import signal
import subprocess
import sys
import time

PHASES = ["train", "chase", "faults", "rearm", "ros2", "mocap", "clock", "services", "services_estop",
          "services_fallback", "services_refused", "evader_policy"]


def fail(msg):
    sys.exit(f"FAIL: {msg}")


def expect(cond, msg):
    if not cond:
        fail(msg)


def main():
    args = [a for a in sys.argv[1:] if a != "--sanitizers"]
    sanitizers = len(args) != len(sys.argv) - 1
    if len(args) != 5 or args[4] not in PHASES:
        sys.exit(__doc__)
    dener, config, loopback, work, phase = args
    os.makedirs(work, exist_ok=True)
    policy_dir = os.path.join(work, "policy")
    if phase == "train":
        return train(dener, config, policy_dir, 100 if sanitizers else 2500)
    policy = os.path.join(policy_dir, "policy.safetensors")
    expect(os.path.exists(policy), f"{policy} missing: the train phase (fixture) must run first")
    out = os.path.join(work, phase)
    os.makedirs(out, exist_ok=True)
    Loop(dener, loopback, policy, out, phase, learned=not sanitizers).run()


def train(dener, config, out_dir, episodes):
    # 5 pursuers and 1 evader as in the deployment; no obstacles (the loop has none); local
    # observations (decentralised: each pursuer sees only what is near it); quick_knn's learner
    # (learning starts after 512 episodes). After 2,500 episodes the loop's mean distance falls
    # to 0.59 / 0.54 / 0.48 / 0.39 of its start with train.seed 0 / 1 / 2 / 3 (the check wants
    # < 0.75; an untrained policy stays at 1.03). Cheaper learners (batch 256) evaluate as well
    # in the world but chase worse in the loop (0.78 with seed 1).
    if os.path.exists(out_dir):
        import shutil
        shutil.rmtree(out_dir)
    cmd = [dener, "train", config, "--set", "world.n_pursuers=5", "--set", "world.n_obstacles=0",
           "--set", 'world.obs_mode="local"', "--set", "eval.episodes=0", "--set", "train.checkpoint_every=0",
           "--episodes", str(episodes), "--out", out_dir]
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    print(f"$ {' '.join(cmd)} -> {p.returncode} ({time.monotonic() - t0:.1f} s)")
    if p.returncode != 0:
        print(p.stdout + p.stderr)
        fail("dener train failed")
    expect(os.path.exists(os.path.join(out_dir, "policy.safetensors")), "no policy.safetensors")


def own_domain(lo, hi):
    # The first domain in lo .. hi (from one picked by the PID) whose lock file this process can
    # lock; held until it exits, so concurrent runs (other phases, other build directories, the
    # C++ tests in 100 .. 199 with the same scheme) never share a domain or an emergency stop.
    import fcntl
    n = hi - lo + 1
    for k in range(n):
        d = lo + (os.getpid() + k) % n
        f = open(f"/tmp/dener-dds-test-domain-{d}.lock", "a")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            continue
        _held_locks.append(f)
        return d
    return lo + os.getpid() % n


_held_locks = []


class Loop:
    # Pursuers in a column at x = -0.8 on the ground, the evader hovering at (0.6, 0.1): the
    # starting distances are 1.4 .. 1.55 m.
    START = [-0.8, -0.6, -0.8, -0.3, -0.8, 0.0, -0.8, 0.3, -0.8, 0.6, 0.6, 0.1]

    def __init__(self, dener, loopback, policy, out, phase, learned):
        self.dener, self.loopback, self.policy, self.out, self.phase = dener, loopback, policy, out, phase
        self.learned = learned
        pid = os.getpid()
        self.domain = own_domain(1, 99)
        tag = f"t{pid}{phase[0]}"
        self.names = [f"{tag}cf{i}" for i in range(1, 7)]
        self.pursuers, self.evader = self.names[:5], self.names[5]

    def path(self, name):
        return os.path.join(self.out, name)

    def env(self, trace=None):
        e = dict(os.environ)
        uri = "file://" + self.loopback
        if trace:
            uri += f",<Tracing><Verbosity>config</Verbosity><OutputFile>{trace}</OutputFile></Tracing>"
        e["CYCLONEDDS_URI"] = uri
        e.pop("ROS_DOMAIN_ID", None)
        return e

    def start(self, args, env, name):
        cmd = [self.dener] + args
        print("$ " + " ".join(cmd), flush=True)
        err = open(self.path(name + ".stderr"), "w")
        return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, env=env), cmd

    def finish(self, proc, sig, rc, name, timeout=30):
        if sig is not None:
            proc.send_signal(sig)
        try:
            got = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
            fail(f"{name} did not exit within {timeout} s after {sig!r}")
        if got != rc:
            print(open(self.path(name + ".stderr")).read())
            fail(f"{name} exited {got}, expected {rc}")
        print(f"{name}: exit {got} as expected", flush=True)

    def wait_motors_off(self, timeout=5.0):
        # deploy exits once its poses say every pursuer is down (below 0.10 m), which can come
        # before simproxy's drone ends its high-level land and stops its motors (its last 0.02 m
        # or so); stopping simproxy at once would record that instant (a failure seen in CI).
        # So wait, up to `timeout`, for simproxy's log to say each pursuer's motors went off;
        # the checks that follow still fail if one never did.
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            with open(self.path("simproxy.log")) as f:
                off = [ln for ln in f if "motors off" in ln]
            if all(any(ln.split("] ", 1)[-1].startswith(n + ":") for ln in off) for n in self.pursuers):
                return
            time.sleep(0.05)
        print(f"simproxy's log does not say every pursuer's motors went off within {timeout} s", flush=True)

    def simproxy_args(self, extra):
        return (["simproxy", "--drones", ",".join(self.names), "--evader", self.evader, "--domain", str(self.domain),
                 "--start=" + ",".join(str(v) for v in self.START), "--summary", self.path("simproxy.json"),
                 "--log", self.path("simproxy.log")] + extra)

    def deploy_args(self, extra):
        return (["deploy", "--policy", self.policy, "--pursuers", ",".join(self.pursuers), "--evader", self.evader,
                 "--domain", str(self.domain), "--summary", self.path("deploy.json"), "--log", self.path("deploy.log")]
                + extra)

    def run(self):
        getattr(self, "run_" + self.phase)()
        print(f"PASS: {self.phase}")

    # -----------------------------------------------------------------------------------------

    def check_distance_falls(self, sim):
        # sim: a summary with per-second distances (simproxy's, or deploy's over its own drones)
        d = sim["distance"]
        if not self.learned:
            print("(sanitizer build: an untrained policy, the distance is not checked)")
            return
        expect(len(d) >= 8, f"only {len(d)} per-second distance samples")
        first = d[0]["mean"]  # before the pursuers have taken off
        best_late = min(s["mean"] for s in d[-4:])
        means = ", ".join("%.2f" % s["mean"] for s in d)
        print(f"mean distance to the evader each second: {means} m")
        expect(first > 1.2, f"the start is {first:.3f} m from the evader, expected > 1.2 (the --start layout)")
        expect(best_late < 0.75 * first,
               f"the pursuers did not close in: mean distance {first:.3f} m -> {best_late:.3f} m (want < 75%)")

    def check_landed(self, dep, sim, end):
        expect(dep["end"] == end, f"deploy ended by {dep['end']}, expected {end}")
        # simproxy's drones follow their setpoints: no tracking failure; LANDED comes from their poses.
        expect(dep["tracking_failures"] == 0, f"{dep['tracking_failures']} tracking failures")
        for dr in dep["drones"]:
            if dr["role"] == "pursuer":
                expect(dr["final_mode"] == "LANDED", f"{dr['name']} ended {dr['final_mode']}, expected LANDED")
                modes = [m["mode"] for m in dr["modes"]]
                expect(modes[-2:] == ["LAND", "LANDED"], f"{dr['name']}: modes {modes} do not end LAND, LANDED")
        for dr in sim["drones"]:
            if dr["role"] == "pursuer":
                expect(dr["final"]["z"] < 0.05, f"{dr['name']} is still at z = {dr['final']['z']:.2f} m")

    def check_trace(self, trace):
        text = open(trace).read()
        sel = [ln for ln in text.splitlines() if "selected interfaces:" in ln]
        expect(sel, f"{trace}: no 'selected interfaces' line")
        for ln in sel:
            chosen = ln.split("selected interfaces:", 1)[1].strip()
            expect(chosen.startswith("lo ") and chosen.count("(index") == 1,
                   f"{trace}: Cyclone selected '{chosen}', expected the loopback interface lo alone")
        expect("AllowMulticast/#text: false" in text, f"{trace}: multicast is not off")
        peers = [ln for ln in text.splitlines() if "add_peer_addresses" in ln]
        expect(peers, f"{trace}: no peer addresses")
        for ln in peers:
            addrs = [a for a in ln.split("add ", 1)[1].replace(",", " ").split() if a.startswith("udp/")]
            expect(addrs and all(a.startswith("udp/127.0.0.1:") for a in addrs), f"{trace}: peers {addrs}")

    def run_chase(self):
        sim_trace, dep_trace = self.path("simproxy.trace"), self.path("deploy.trace")
        sim, _ = self.start(self.simproxy_args([]), self.env(sim_trace), "simproxy")
        dep, _ = self.start(self.deploy_args([]), self.env(dep_trace), "deploy")
        time.sleep(11.0)
        self.finish(dep, signal.SIGINT, 130, "deploy")  # lands first, then exits
        self.finish(sim, signal.SIGTERM, 143, "simproxy")
        d, s = self.load()
        self.check_distance_falls(s)
        self.check_landed(d, s, "SIGINT")
        expect(s["end"] == "SIGTERM", f"simproxy ended by {s['end']}")
        expect(d["poses_rejected"] == 0, f"{d['poses_rejected']} poses rejected in a clean run")
        self.check_trace(sim_trace)
        self.check_trace(dep_trace)

    def run_ros2(self):
        sim, _ = self.start(self.simproxy_args(["--mode", "ros2"]), self.env(), "simproxy")
        dep, _ = self.start(self.deploy_args(["--mode", "ros2", "--setpoint", "full_state"]), self.env(), "deploy")
        time.sleep(11.0)
        self.finish(dep, signal.SIGTERM, 143, "deploy")
        self.finish(sim, signal.SIGINT, 130, "simproxy")
        d, s = self.load()
        self.check_distance_falls(s)
        self.check_landed(d, s, "SIGTERM")
        # Graph presence: both show as ROS 2 nodes by default (--ros-node; the bytes of their
        # ros_discovery_info entry are DdsWire.DiscoveryInfoBytes's).
        expect(d["ros_node"] == "/dener_deploy" and s["ros_node"] == "/dener_simproxy",
               f"ROS 2 nodes: deploy {d['ros_node']}, simproxy {s['ros_node']}")
        expect("ROS 2 graph: node /dener_deploy on ros_discovery_info" in open(self.path("deploy.log")).read(),
               "deploy.log does not name its ROS 2 node")
        # ros2 setpoints carry no mode: the proxy saw them all as mode 0.
        for dr in s["drones"]:
            if dr["role"] == "pursuer":
                expect(dr["setpoints"] > 50, f"{dr['name']}: only {dr['setpoints']} setpoints arrived")

    def run_faults(self):
        stale, nan = self.names[1], self.names[2]
        cfg = ["--dds-config", self.loopback]
        sim, _ = self.start(self.simproxy_args(cfg + ["--stale-drone", stale, "--stale-after", "4", "--nan-drone", nan,
                                                      "--nan-after", "4", "--estop-after", "9"]), self.env(), "simproxy")
        dep, _ = self.start(self.deploy_args(cfg + ["--duration", "12"]), self.env(), "deploy")
        self.finish(dep, None, 0, "deploy", timeout=40)
        self.finish(sim, signal.SIGTERM, 143, "simproxy")
        d, s = self.load()
        self.check_stale_and_nan(d, s, stale, nan, open(self.path("deploy.log")).read())
        # What the proxy got: after the HOLD of the stale and NaN drones no CHASE setpoint for
        # them; after the first ESTOP setpoint of a drone nothing but ESTOP for it.
        dd = {x["name"]: x for x in d["drones"]}
        sd = {x["name"]: x for x in s["drones"]}
        expect(s["estop_t"] is not None, "simproxy did not publish the emergency stop")
        for n in self.pursuers:
            got = [m["mode"] for m in sd[n]["mode_changes"]]
            if n in (stale, nan):
                expect("CHASE" not in got[got.index("HOLD"):], f"{n}: the proxy got setpoint modes {got}")
            expect("ESTOP" in got and set(got[got.index("ESTOP"):]) == {"ESTOP"},
                   f"{n}: the proxy got setpoint modes {got}")
            expect(dd[n]["setpoints_sent"]["ESTOP"] > 0, f"{n}: no stop setpoint sent")
        self.check_distance_falls(s)

    def check_stale_and_nan(self, d, s, stale, nan, log):
        # Deploy's side of a run whose stale and NaN drones' poses stop or turn NaN at 4 s, with
        # an emergency stop at 9 s (faults, mocap): NaN poses rejected, counted and logged with
        # the reason; every pose source found, the two faulty ones lost; those two hold, then
        # land and never chase again, the others chase on (each pursuer acts on its own); every
        # pursuer ESTOP in the same tick.
        dd = {x["name"]: x for x in d["drones"]}
        expect(dd[nan]["poses_rejected"] > 0, f"{nan}: no pose rejected")
        expect("not finite" in dd[nan]["first_rejection"], f"{nan}: rejection '{dd[nan]['first_rejection']}'")
        expect(f"{nan}: pose rejected" in log, "deploy.log does not log the rejected poses")
        for n in self.names:
            expect(f"pose source for {n} found" in log, f"deploy.log does not log {n}'s pose source found")
        for n in (stale, nan):
            expect(f"{n}: pose source lost" in log, f"deploy.log does not log {n}'s pose source lost")
        expect(d["tracking_failures"] == 0, f"{d['tracking_failures']} tracking failures with drones that follow")
        for n in self.names:
            if n != nan:
                expect(dd[n]["poses_rejected"] == 0, f"{n}: {dd[n]['poses_rejected']} poses rejected")
                expect(dd[n]["poses_accepted"] > 100, f"{n}: only {dd[n]['poses_accepted']} poses accepted")
        expect(d["estop"]["engaged"] and d["estop"]["t"] is not None, "deploy never saw the emergency stop")
        for n in self.pursuers:
            modes = [m["mode"] for m in dd[n]["modes"]]
            if n in (stale, nan):
                after = [m for m in modes[modes.index("CHASE"):] if m != "LANDED"]
                expect(after == ["CHASE", "HOLD", "LAND", "ESTOP"],
                       f"{n}: modes {modes}, expected ... CHASE, HOLD, LAND, LANDED, ESTOP")
                hold_t = [m["t"] for m in dd[n]["modes"] if m["mode"] == "HOLD"][0]
                expect(hold_t > 4.0, f"{n} held at {hold_t:.2f} s, before its fault began")
            else:
                expect(modes[-2:] == ["CHASE", "ESTOP"], f"{n}: modes {modes}, expected to chase until the stop")
        stop_ts = {n: [m["t"] for m in dd[n]["modes"] if m["mode"] == "ESTOP"] for n in self.pursuers}
        expect(all(len(v) == 1 for v in stop_ts.values()), f"ESTOP changes {stop_ts}")
        expect(len({v[0] for v in stop_ts.values()}) == 1, f"the pursuers stopped in different ticks: {stop_ts}")

    def run_mocap(self):
        # simproxy flies a 7th drone deploy does not know: in the frames, a body of an unknown
        # name, named so that a prefix match would take it for cf1's (t..cf1 / t..cf10).
        stale, nan, first = self.names[1], self.names[2], self.names[0]
        unknown = first + "0"
        sim_args = ["simproxy", "--drones", ",".join(self.names + [unknown]), "--evader", self.evader,
                    "--domain", str(self.domain), "--start=" + ",".join(str(v) for v in self.START + [0.9, -0.9]),
                    "--summary", self.path("simproxy.json"), "--log", self.path("simproxy.log"),
                    "--mode", "ros2", "--poses", "mocap", "--stale-drone", stale, "--stale-after", "4",
                    "--nan-drone", nan, "--nan-after", "4", "--estop-after", "9"]
        sim, _ = self.start(sim_args, self.env(), "simproxy")
        dep, _ = self.start(self.deploy_args(["--mode", "ros2", "--poses", "mocap", "--duration", "12"]), self.env(),
                            "deploy")
        self.finish(dep, None, 0, "deploy", timeout=40)
        self.finish(sim, signal.SIGTERM, 143, "simproxy")
        d, s = self.load()
        log = open(self.path("deploy.log")).read()
        sim_log = open(self.path("simproxy.log")).read()
        expect(d["poses"] == "mocap" and s["poses"] == "mocap", f"poses: deploy {d['poses']}, simproxy {s['poses']}")
        expect("poses from rt/poses (motion_capture_tracking NamedPoseArray" in log,
               "deploy.log does not say it reads the NamedPoseArray on rt/poses")
        expect("poses on rt/poses (one NamedPoseArray" in sim_log, "simproxy.log does not say it publishes rt/poses")
        # The unknown body: deploy never takes it for a drone (nothing about it in its log), and
        # cf1, whose name it extends, has no rejected pose (a mixed-up pose would jump 1 m).
        expect([x["name"] for x in d["drones"]] == self.names, f"deploy's drones {[x['name'] for x in d['drones']]}")
        expect(unknown not in log, f"deploy.log mentions the unknown body {unknown}")
        expect(any(x["name"] == unknown for x in s["drones"]), f"simproxy did not fly {unknown}")
        self.check_stale_and_nan(d, s, stale, nan, log)
        self.check_distance_falls(d)

    def run_clock(self):
        ros = ["--mode", "ros2", "--clock", "ros"]
        sim, _ = self.start(self.simproxy_args(ros + ["--clock-freeze-after", "4", "--clock-freeze-for", "1"]),
                            self.env(), "simproxy")
        dep, _ = self.start(self.deploy_args(ros + ["--duration", "10"]), self.env(), "deploy")
        self.finish(dep, None, 0, "deploy", timeout=40)
        self.finish(sim, signal.SIGTERM, 143, "simproxy")
        d, s = self.load()
        log = open(self.path("deploy.log")).read()
        sim_log = open(self.path("simproxy.log")).read()
        expect(d["clock"] == "ros" and s["clock"] == "ros", f"clock: deploy {d['clock']}, simproxy {s['clock']}")
        expect("stamps and pose ages in the simulated time of /clock (rt/clock)" in log,
               "deploy.log does not say it keeps the simulated time")
        expect("simulated time on /clock (rt/clock)" in sim_log, "simproxy.log does not say it publishes /clock")
        expect("simulation paused at simulated" in sim_log and "simulation runs again" in sim_log,
               "simproxy.log does not log the pause and the resumption")
        # The simulated time: the steps' sum, from 0; the pause (1 s) is missing from it.
        clock_s, elapsed = s["clock_s"], s["elapsed_s"]
        expect(clock_s is not None and 0.8 < elapsed - clock_s < 3.0,
               f"simulated time {clock_s} s after {elapsed:.2f} s, expected about 1 s less (the pause)")
        # Poses stamped in simulated time were accepted: judged by the system clock each would
        # be 1.7e9 s old. Only poses that came before the first /clock may be rejected.
        dd = {x["name"]: x for x in d["drones"]}
        for n in self.names:
            expect(dd[n]["poses_accepted"] > 100, f"{n}: only {dd[n]['poses_accepted']} poses accepted")
            expect(dd[n]["poses_rejected"] < 20, f"{n}: {dd[n]['poses_rejected']} poses rejected")
            expect(dd[n]["poses_rejected"] == 0 or "no /clock" in dd[n]["first_rejection"],
                   f"{n}: pose rejected: {dd[n]['first_rejection']}")
            # Once each: the poses of the paused simulation, the same instant again, keep it lost.
            expect(log.count(f"{n}: pose source lost") == 1 and log.count(f"{n}: pose source back") == 1,
                   f"deploy.log does not log {n}'s poses growing old during the pause and coming back, once each")
        # deploy's setpoints carry /clock's time: within what simproxy published, not the epoch.
        sd = {x["name"]: x for x in s["drones"]}
        for n in self.pursuers:
            st = sd[n]["setpoint_stamps"]
            expect(st is not None and 0 < st["min"] <= st["max"] <= clock_s + 1e-6,
                   f"{n}: setpoint stamps {st}, expected within the simulated time (0, {clock_s}]")
            # The pause: every pursuer held (its poses grew old) and chased again after it.
            modes = [m["mode"] for m in dd[n]["modes"]]
            expect("CHASE" in modes, f"{n}: modes {modes}")
            flown = modes[modes.index("CHASE"):]
            expect(flown[:3] == ["CHASE", "HOLD", "CHASE"] and "LANDED" not in flown[:4],
                   f"{n}: modes {modes}, expected CHASE, HOLD (the pause), CHASE, then the landing")
            hold_t = [m["t"] for m in dd[n]["modes"] if m["mode"] == "HOLD"][0]
            expect(3.0 < hold_t < 5.5, f"{n} held at {hold_t:.2f} s, the pause began about 4 s into simproxy's run")
        expect(d["tracking_failures"] == 0, f"{d['tracking_failures']} tracking failures")

    def run_rearm(self):
        # cf2's poses stop at 4 s for 3 s: it holds, lands (the simulated drone comes down on
        # the stream), and is LANDED once its poses, back at 7 s, say it is on the ground. It
        # must stay there by itself; SIGUSR1 at 10 s takes it off again, and it chases.
        stale = self.names[1]
        sim, _ = self.start(self.simproxy_args(["--stale-drone", stale, "--stale-after", "4", "--stale-for", "3",
                                                "--duration", "30"]), self.env(), "simproxy")
        dep, _ = self.start(self.deploy_args(["--duration", "16"]), self.env(), "deploy")
        time.sleep(10.0)
        expect(dep.poll() is None, "deploy ended early")
        dep.send_signal(signal.SIGUSR1)
        self.finish(dep, None, 0, "deploy", timeout=40)
        self.finish(sim, signal.SIGTERM, 143, "simproxy")
        d, _ = self.load()
        dd = {x["name"]: x for x in d["drones"]}
        changes = dd[stale]["modes"]
        modes = [m["mode"] for m in changes]
        flown = modes[modes.index("CHASE"):]
        expect(flown[:4] == ["CHASE", "HOLD", "LAND", "LANDED"] and flown[4:6] == ["TAKEOFF", "CHASE"],
               f"{stale}: modes {modes}, expected CHASE, HOLD, LAND, LANDED, then TAKEOFF, CHASE after SIGUSR1")
        log = open(self.path("deploy.log")).read()
        usr1 = [ln for ln in log.splitlines() if f"SIGUSR1: takeoff for {stale}" in ln]
        expect(usr1, "deploy.log does not log the re-arm")
        t_usr1 = float(usr1[0].split("]")[0].strip("[ "))  # deploy's clock, as the modes' t
        landed_t = [m["t"] for m in changes if m["mode"] == "LANDED"][0]
        again_t = [m["t"] for m in changes if m["mode"] == "TAKEOFF"][1]
        expect(landed_t < t_usr1 - 1.0, f"{stale} landed at {landed_t:.2f} s, SIGUSR1 came at {t_usr1:.2f} s")
        expect(again_t >= t_usr1 - 0.001, f"{stale} took off again at {again_t:.2f} s, before SIGUSR1 ({t_usr1:.2f} s): by itself")
        expect(f"{stale}: pose source back" in log, f"deploy.log does not log {stale}'s pose source back")
        for n in self.pursuers:
            if n != stale:
                ms = [m["mode"] for m in dd[n]["modes"]]
                expect(ms.count("TAKEOFF") == 1 and "HOLD" not in ms, f"{n}: modes {ms}")

    def run_services_pair(self, sim_extra, duration):
        # Both sides with --use-services: deploy for `duration` s (then it lands and exits 0).
        args = ["--mode", "ros2", "--use-services"]
        sim, _ = self.start(self.simproxy_args(args + sim_extra), self.env(), "simproxy")
        dep, _ = self.start(self.deploy_args(args + ["--duration", str(duration)]), self.env(), "deploy")
        self.finish(dep, None, 0, "deploy", timeout=40)
        if "--estop-after" not in sim_extra:  # an emergency stop cuts the motors as it is answered
            self.wait_motors_off()
        self.finish(sim, signal.SIGTERM, 143, "simproxy")
        d, s = self.load()
        # What deploy called (its outcomes) and what simproxy answered, in order; the request
        # headers' sequence numbers tie the two lists together.
        called = [(c["service"], c["outcome"]) for c in d["services"]]
        served = [c["service"] for c in s["services"]]
        print(f"deploy called {called}; simproxy served {served}", flush=True)
        expect([c["seq"] for c in d["services"]] == [c["seq"] for c in s["services"]],
               f"sequence numbers: deploy {[c['seq'] for c in d['services']]}, simproxy "
               f"{[c['seq'] for c in s['services']]}")
        for c in s["services"]:
            expect(c["replied"] is not None, f"simproxy did not answer {c['service']}")
        ds = {x["name"]: x for x in d["drones"]}
        ss = {x["name"]: x for x in s["drones"]}
        takeoff = s["services"][0]
        expect(takeoff["service"] == "/all/takeoff" and abs(takeoff["height"] - 0.5) < 1e-6
               and abs(takeoff["duration"] - 0.5 / 0.3) < 1e-6,
               f"the first call is {takeoff}, expected /all/takeoff to 0.5 m over 1.667 s (--z, the takeoff ramp)")
        for n in self.pursuers:
            expect(ds[n]["setpoints_sent"]["TAKEOFF"] == 0, f"{n}: the takeoff was streamed too")
            expect(ds[n]["setpoints_sent"]["CHASE"] > 20, f"{n}: only {ds[n]['setpoints_sent']['CHASE']} chase setpoints")
            expect(ss[n]["setpoints"] > 20, f"{n}: only {ss[n]['setpoints']} setpoints reached simproxy")
            first = ss[n]["mode_changes"][0]["t"]
            expect(first > takeoff["t"], f"{n}: a setpoint at {first:.2f} s before the takeoff call at {takeoff['t']:.2f} s")
            expect(n in takeoff["applied_to"], f"{n} did not take off: {takeoff}")
            expect(ss[n]["final"]["z"] < 0.05 and not ss[n]["final"]["motors"],
                   f"{n} ended at z {ss[n]['final']['z']:.2f} m, motors {ss[n]['final']['motors']}")
        return d, s, called, ds, ss

    def run_services(self):
        d, s, called, ds, ss = self.run_services_pair([], 6)
        expect(called == [("/all/takeoff", "replied"), ("/all/notify_setpoints_stop", "replied"),
                          ("/all/land", "replied")], f"deploy's calls {called}")
        expect([c["service"] for c in s["services"]] == ["/all/takeoff", "/all/notify_setpoints_stop", "/all/land"],
               "simproxy's calls are not takeoff, notify_setpoints_stop, land")
        notify, land = s["services"][1], s["services"][2]
        expect(notify["remain_valid_ms"] == 100, f"notify_setpoints_stop: {notify}")
        expect(land["height"] == 0.0 and abs(land["duration"] - 0.5 / 0.3) < 1e-6, f"land: {land}")
        for n in self.pursuers:
            # A drone still streaming would have ignored the land (streamed setpoints preempt it).
            expect(n in land["applied_to"] and n in notify["applied_to"], f"{n}: notify {notify}, land {land}")
            expect(ss[n]["last_setpoint_t"] < land["t"], f"{n}: a setpoint at {ss[n]['last_setpoint_t']:.2f} s, "
                                                         f"after the land call at {land['t']:.2f} s")
            expect(ds[n]["setpoints_sent"]["LAND"] == 0, f"{n}: the landing was streamed too")
        self.check_landed(d, s, "duration")

    def run_services_estop(self):
        d, s, called, ds, ss = self.run_services_pair(["--estop-after", "4"], 6)
        expect(called == [("/all/takeoff", "replied"), ("/all/emergency", "replied")], f"deploy's calls {called}")
        emergency = s["services"][1]
        expect(emergency["service"] == "/all/emergency" and emergency["t"] >= s["estop_t"],
               f"simproxy's second call {emergency}, the stop at {s['estop_t']}")
        for n in self.pursuers:
            expect(n in emergency["applied_to"], f"{n}: emergency {emergency}")
            expect(ds[n]["final_mode"] == "ESTOP", f"{n} ended {ds[n]['final_mode']}")
            expect(ss[n]["after_estop"] == 0, f"{n}: {ss[n]['after_estop']} setpoints after the stop")

    def run_services_fallback(self):
        sim, _ = self.start(self.simproxy_args(["--mode", "ros2", "--use-services", "--services-silent-after", "3"]),
                            self.env(), "simproxy")
        dep, _ = self.start(self.deploy_args(["--mode", "ros2", "--use-services", "--duration", "4"]), self.env(),
                            "deploy")
        self.finish(dep, None, 0, "deploy", timeout=40)
        self.finish(sim, signal.SIGTERM, 143, "simproxy")
        d, s = self.load()
        called = [(c["service"], c["outcome"]) for c in d["services"]]
        expect(called == [("/all/takeoff", "replied"), ("/all/notify_setpoints_stop", "no reply")],
               f"deploy's calls {called}")
        expect(s["services_dropped"] == 1, f"simproxy dropped {s['services_dropped']} calls, expected the notify")
        expect("streaming the landing setpoints instead" in open(self.path("deploy.log")).read(),
               "deploy.log does not say it fell back to the streamed landing")
        for dr in d["drones"]:
            if dr["role"] == "pursuer":
                expect(dr["setpoints_sent"]["LAND"] > 0, f"{dr['name']}: no landing setpoint streamed")
        # The streamed landing took over before a Crazyflie's watchdog would have cut the motors
        # (2 s without a setpoint; deploy gives the notify 0.25 s: a margin, not a timing test,
        # so this only catches a fallback that waits about as long as the watchdog or longer).
        expect("no setpoint for 2 s: motors off" not in open(self.path("simproxy.log")).read(),
               "a pursuer's motors stopped for want of setpoints while deploy waited for the notify's reply")
        self.check_landed(d, s, "duration")

    def run_services_refused(self):
        sim, _ = self.start(self.simproxy_args(["--mode", "ros2"]), self.env(), "simproxy")
        dep, _ = self.start(self.deploy_args(["--mode", "ros2", "--use-services", "--duration", "20"]), self.env(),
                            "deploy")
        self.finish(dep, None, 1, "deploy", timeout=40)
        self.finish(sim, signal.SIGTERM, 143, "simproxy")
        d, s = self.load()
        expect(d["end"] == "takeoff refused", f"deploy ended by {d['end']}")
        expect([(c["service"], c["outcome"]) for c in d["services"]] == [("/all/takeoff", "no server matched")],
               f"deploy's calls {d['services']}")
        expect("takeoff refused" in open(self.path("deploy.stderr")).read(), "deploy's stderr does not say why")
        for dr in s["drones"]:
            if dr["role"] == "pursuer":
                expect(dr["setpoints"] == 0 and dr["final"]["z"] == 0.0, f"{dr['name']} was flown: {dr}")

    def run_evader_policy(self):
        sim, _ = self.start(self.simproxy_args(["--evader-policy", self.policy, "--duration", "3"]), self.env(),
                            "simproxy")
        self.finish(sim, None, 0, "simproxy", timeout=30)
        with open(self.path("simproxy.json")) as f:
            s = json.load(f)
        e = [d for d in s["drones"] if d["role"] == "evader"][0]
        moved = ((e["final"]["x"] - self.START[10]) ** 2 + (e["final"]["y"] - self.START[11]) ** 2) ** 0.5
        print(f"the policy's evader moved {moved:.2f} m, top speed {e['max_speed']:.2f} m/s")
        if self.learned:  # an untrained actor's force commands are tiny
            expect(moved > 0.3, f"the policy's evader moved only {moved:.2f} m in 3 s")
        expect(e["max_speed"] <= 1.3 + 1e-9, f"the evader flew at {e['max_speed']:.3f} m/s > its 1.3 m/s")
        for d in s["drones"]:
            if d["role"] == "pursuer":
                expect(d["final"]["z"] == 0.0 and not d["final"]["motors"], f"{d['name']} flew without setpoints")

    def load(self):
        with open(self.path("deploy.json")) as f:
            d = json.load(f)
        with open(self.path("simproxy.json")) as f:
            s = json.load(f)
        return d, s


if __name__ == "__main__":
    main()

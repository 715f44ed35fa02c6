#!/usr/bin/env python3
"""Multi-host tests of magtensor: three vehicle computers emulated by network namespaces.

Each host is a network namespace with one veth link to a bridge that lives in a fourth
("switch") namespace, an address inside the namespace only (10.77.0.1 sensor, .2 mission, .3
payload, as in deploy/hosts/three-host*/), a multicast route, and its own /dev/shm (the
launcher runs in a private mount namespace with a tmpfs there, as real hosts have). Each host
runs its shipped manifest under magtensor-launch with the default, non-loopback profiles.
Nothing is created in the namespace the test is started from; names carry the test's pid, so
parallel runs (ctest -j) never meet; every process, namespace and mount (the mount namespaces
die with their processes) is removed at the end, also on failure, and namespaces left behind
by a killed earlier run (dead pid in their name) are removed at start.

No link impairment (delay/loss): the kernel has no sch_netem, and the cases here need none;
a link cut is the switch-side veth taken down and up again.

usage: netns_harness.py CASE --bin DIR --source DIR --work DIR     (root; exit 77 = skipped)
also:  netns_harness.py demo --bin DIR --source DIR --work DIR [--discovery MODE]
       (the three-host example for a newcomer: runs it, prints what each host did)
"""
import json
import os
import re
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "multiprocess"))
sys.path.insert(0, os.path.join(HERE, "..", "..", "components", "tools"))
from magtensor_launch import LaunchError as TestFailure, Proc, check  # noqa: E402
import mp_harness  # noqa: E402

SKIP = 77
HOSTS = {"sensor": "10.77.0.1", "mission": "10.77.0.2", "payload": "10.77.0.3"}
PREFIX = "mt9"  # namespace names: mt9<pid>-<role>


def sh(*args, check_rc=True):
    r = subprocess.run(list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if check_rc and r.returncode != 0:
        raise TestFailure(f"{' '.join(args)}: exit {r.returncode}: {r.stderr.strip()}")
    return r


def list_netns():
    r = sh("ip", "netns", "list", check_rc=False)
    return [l.split()[0] for l in r.stdout.splitlines() if l.strip()]


def remove_stale():
    """Namespaces of earlier runs of this harness whose process is gone."""
    for ns in list_netns():
        m = re.match(PREFIX + r"(\d+)-", ns)
        if m and not os.path.exists(f"/proc/{m.group(1)}"):
            kill_ns_pids(ns)
            sh("ip", "netns", "del", ns, check_rc=False)


def kill_ns_pids(ns):
    r = sh("ip", "netns", "pids", ns, check_rc=False)
    for pid in r.stdout.split():
        try:
            os.kill(int(pid), signal.SIGKILL)
        except (ProcessLookupError, ValueError):
            pass


class Network:
    """The switch namespace with its bridge, and one namespace per host."""

    def __init__(self):
        self.tag = f"{PREFIX}{os.getpid()}"
        self.switch = f"{self.tag}-switch"
        self.ns = {}
        self.created = []

    def add_ns(self, name):
        sh("ip", "netns", "add", name)
        self.created.append(name)
        sh("ip", "-n", name, "link", "set", "lo", "up")

    def up(self):
        self.add_ns(self.switch)
        sh("ip", "-n", self.switch, "link", "add", "br0", "type", "bridge")
        sh("ip", "-n", self.switch, "link", "set", "br0", "up")
        for i, (host, addr) in enumerate(HOSTS.items()):
            ns = f"{self.tag}-{host}"
            self.add_ns(ns)
            self.ns[host] = ns
            port = f"p{host}"  # switch side (names are per namespace, nothing in the caller's)
            sh("ip", "-n", self.switch, "link", "add", port, "type", "veth", "peer", "name", "eth0", "netns", ns)
            sh("ip", "-n", self.switch, "link", "set", port, "master", "br0")
            sh("ip", "-n", self.switch, "link", "set", port, "up")
            sh("ip", "-n", ns, "addr", "add", f"{addr}/24", "dev", "eth0")
            sh("ip", "-n", ns, "link", "set", "eth0", "up")
            sh("ip", "-n", ns, "route", "add", "224.0.0.0/4", "dev", "eth0")
        # Wait for the links (carrier) before any participant starts.
        deadline = time.monotonic() + 10
        for host, ns in self.ns.items():
            while "LOWER_UP" not in sh("ip", "-n", ns, "link", "show", "eth0").stdout:
                check(time.monotonic() < deadline, f"link of {host} not up within 10 s")
                time.sleep(0.05)

    def cut(self, host):
        sh("ip", "-n", self.switch, "link", "set", f"p{host}", "down")

    def restore(self, host):
        sh("ip", "-n", self.switch, "link", "set", f"p{host}", "up")

    def exec_args(self, host, *argv):
        """argv run in host's namespace with a private /dev/shm (own mount namespace)."""
        return ["ip", "netns", "exec", self.ns[host], "unshare", "--mount", "--propagation", "private",
                "sh", "-c", 'mount -t tmpfs -o size=512m,mode=1777 tmpfs /dev/shm && exec "$@"', "sh", *argv]

    def down(self):
        problems = []
        for ns in reversed(self.created):
            kill_ns_pids(ns)
        for ns in reversed(self.created):
            r = sh("ip", "netns", "del", ns, check_rc=False)
            if r.returncode != 0:
                problems.append(f"cannot delete namespace {ns}: {r.stderr.strip()}")
        left = [n for n in list_netns() if n.startswith(self.tag + "-")]
        if left:
            problems.append(f"namespaces left behind: {left}")
        return problems


class Session:
    def __init__(self, opts):
        self.opts = opts
        self.bin = opts.bin
        self.src = opts.source
        self.work = opts.work
        os.makedirs(self.work, exist_ok=True)
        self.net = Network()
        self.procs = []
        self.capture = None
        self.cwd = os.getcwd()

    def setup(self):
        self.net.up()  # inside run_cases: a half-built network is removed too

    def launch(self, host, manifest, name=None):
        """magtensor-launch HOST.xml in host's namespace; stdout (the recorder's JSON) kept."""
        path = manifest if os.path.isabs(manifest) else os.path.join(self.src, "deploy", "hosts", manifest)
        workdir = os.path.join(self.work, host)
        os.makedirs(workdir, exist_ok=True)
        os.chdir(workdir)  # the recorder writes its CSV in the launcher's working directory
        try:
            p = Proc(name or host, self.net.exec_args(host, os.path.join(self.bin, "magtensor-launch"), path),
                     self.work)
        finally:
            os.chdir(self.cwd)
        self.procs.append(p)
        return p

    def cleanup(self):
        problems = []
        if self.capture is not None and self.capture.poll() is None:
            self.capture.kill()
            self.capture.wait(5)
        for p in reversed(self.procs):  # SIGTERM: each supervisor stops its components in order
            if p.p.poll() is None:
                p.p.send_signal(signal.SIGTERM)
        for p in reversed(self.procs):
            try:
                p.p.wait(20)
            except subprocess.TimeoutExpired:
                problems.append(f"{p.name}: magtensor-launch did not stop within 20 s of SIGTERM; killed")
                p.p.kill()
                p.p.wait(5)
        problems += self.net.down()
        return problems


def pid_of(launcher, component, start=0):
    m, i = launcher.wait_log(rf"event=component_started name={component} host=\S+ pid=(\d+)", 30, start)
    return int(m.group(1)), i


def eval_scores(s, method):
    r = sh(os.path.join(s.bin, "magtensor-eval"), "--scenario", os.path.join(s.src, "deploy", "scenarios", "paper.xml"),
           "--method", method, "--json")
    for m in json.loads(r.stdout)["methods"]:
        if m["name"] == method:
            return m
    raise TestFailure(f"magtensor-eval printed no '{method}' entry")


def recorder_json(payload):
    for line in reversed(payload.stdout.strip().splitlines()):
        if line.startswith("{"):
            return json.loads(line)
    raise TestFailure(f"payload host printed no recorder JSON; stdout {payload.stdout!r}; log {payload.log_path}")


def start_capture(s):
    """tcpdump on the bridge (switch namespace) counting multicast UDP (RTPS) packets; IGMP
    reports of the kernel are not discovery traffic."""
    s.capture_err = os.path.join(s.work, "tcpdump.err")
    s.capture = subprocess.Popen(["ip", "netns", "exec", s.net.switch, "tcpdump", "-i", "br0", "-n", "-q",
                                  "-w", os.path.join(s.work, "multicast.pcap"), "udp and ip multicast"],
                                 stdout=subprocess.DEVNULL, stderr=open(s.capture_err, "w"))
    deadline = time.monotonic() + 10
    while "listening on" not in open(s.capture_err).read():
        check(s.capture.poll() is None, f"tcpdump exited: {open(s.capture_err).read()}")
        check(time.monotonic() < deadline, "tcpdump not listening within 10 s")
        time.sleep(0.05)


def count_multicast(s):
    """Multicast IPv4 packets seen on the bridge since start_capture()."""
    s.capture.send_signal(signal.SIGINT)
    s.capture.wait(10)
    err = open(s.capture_err).read()
    m = re.search(r"(\d+) packets? captured", err)
    check(m is not None, f"tcpdump printed no packet count: {err!r}")
    return int(m.group(1))


# ---------------------------------------------------------------------------------------------
# Cases

def run_pipeline(s, variant, mode):
    """The three-host example under magtensor-launch: every tensor arrives at the payload host,
    the recorded scores equal magtensor-eval's for the same method, the monitor names every
    component with its host; with unicast peers or a Discovery Server not one multicast packet
    crosses the bridge."""
    has_tcpdump = subprocess.run(["sh", "-c", "command -v tcpdump"], stdout=subprocess.DEVNULL).returncode == 0
    if has_tcpdump:
        start_capture(s)
    mission = s.launch("mission", f"{variant}/mission.xml")
    payload = s.launch("payload", f"{variant}/payload.xml")
    mission.wait_log(r"event=component_started name=identification host=mission", 20)
    # Tensors are VOLATILE: the recorder must have matched the compensator (across hosts)
    # before the first sample, or it misses the first tensors by design.
    payload.wait_log(r"component=recorder event=tensor_writer_matched", 30)
    sensor = s.launch("sensor", f"{variant}/sensor.xml")
    # The acquisition waits for compensation and identification on the mission host (discovery
    # across the bridge), plays the 65 s scenario in real time and exits; so does its host.
    rc = sensor.wait_exit(150)
    check(rc == 0, f"sensor host's launcher exited {rc}; log {sensor.log_path}")
    sensor.wait_log(r"event=host_done host=sensor", 5)
    payload.wait_log(r"component=launch event=component_exited name=recorder host=payload .*status=\"?exit 0", 60)
    # The monitor (payload host) named every component with its host.
    for comp, host in (("acquisition", "sensor"), ("compensation", "mission"), ("identification", "mission"),
                       ("localisation", "payload"), ("recorder", "payload")):
        payload.wait_log(rf"component=monitor event=component_appeared name={comp} host={host} ", 5)
    # The recorder's JSON is on the launcher's stdout, complete once the launcher has stopped.
    payload.p.send_signal(signal.SIGTERM)
    check(payload.wait_exit(30) == 0, f"payload host did not stop cleanly; log {payload.log_path}")
    j = recorder_json(payload)
    check(j["met"] and j["missing"] == 0 and j["distinct_sequences"] == 650 and j["duplicates"] == 0,
          f"tensors incomplete at the payload host: {j['distinct_sequences']}/650, missing {j['missing']}")
    check(j["verify"]["max_abs_diff_compensated_nT_per_m"] <= 1e-9, f"offline mismatch {j['verify']}")
    sc = j["score"]
    ev = eval_scores(s, sc["method"])
    for k in ("rms_before_nT_per_m", "rms_after_nT_per_m", "residual_percent", "compensated_eq32_percent"):
        check(abs(sc["dds"][k] - ev[k]) <= 1e-9 * max(1.0, abs(ev[k])),
              f"{k}: recorded over DDS {sc['dds'][k]} vs magtensor-eval {ev[k]}")
    # Participants are named component@host (what DDS tools show).
    mission.wait_log(r"component=compensation event=participant_created .*participant=compensation@mission "
                     rf"discovery={mode}", 1)
    if has_tcpdump:
        n = count_multicast(s)
        if mode == "multicast":
            check(n > 0, "multicast discovery, yet no multicast packet on the bridge (capture broken?)")
        else:
            check(n == 0, f"{mode} discovery sent {n} multicast packets")
        mc = f", {n} multicast packets on the bridge"
    else:
        mc = " (tcpdump missing: multicast not counted)"
    print(f"{mode}: 650/650 tensors across three hosts, residual {sc['dds']['residual_percent']:.6g} % "
          f"= magtensor-eval's ({sc['method']}){mc}")


def case_pipeline_multicast(s):
    run_pipeline(s, "three-host", "multicast")


def case_pipeline_unicast(s):
    run_pipeline(s, "three-host-unicast", "unicast")


def case_pipeline_discovery_server(s):
    run_pipeline(s, "three-host-server", "server")


def case_kill_compensator(s):
    """kill -9 of the compensator on the mission host: its supervisor restarts it, the new one
    applies the current calibration (TRANSIENT_LOCAL from the identifier), the monitor on the
    payload host reports the restart naming the host, and the recorder reports the gap."""
    mission = s.launch("mission", "three-host/mission.xml")
    payload = s.launch("payload", "three-host/payload.xml")
    pid, _ = pid_of(mission, "compensation")
    payload.wait_log(r"event=component_started name=localisation", 20)
    sensor = s.launch("sensor", "three-host/sensor.xml")
    m, i = mission.wait_log(r"component=compensation event=calibration_applied version=(\d+) ", 90)
    version = m.group(1)  # time-based (issue 10): whatever the identifier issued
    killed_at = time.monotonic()
    os.kill(pid, signal.SIGKILL)
    mission.wait_log(rf"event=component_died name=compensation host=mission pid={pid} status=\"?signal 9", 5, i)
    new_pid, k = pid_of(mission, "compensation", i + 1)
    check(new_pid != pid, "compensator not restarted")
    mission.wait_log(rf"component=compensation event=calibration_applied version={version} ", 20, k)
    applied = time.monotonic() - killed_at
    m, _ = payload.wait_log(rf"component=monitor event=component_(restarted|gone) name=compensation host=mission", 10)
    check(sensor.wait_exit(150) == 0, f"sensor host failed; log {sensor.log_path}")
    # The recorder cannot complete (tensors of the dead compensator's last moments and of the
    # restart are missing): stop the payload host and read what it recorded.
    payload.p.send_signal(signal.SIGTERM)
    check(payload.wait_exit(30) == 0, f"payload host did not stop cleanly; log {payload.log_path}")
    j = recorder_json(payload)
    check(j["missing"] > 0, f"no gap reported although the compensator was killed: {j}")
    check(j["distinct_sequences"] + j["missing"] == 650, f"sequence accounting off: {j}")
    check(j["versions"].get(version, 0) > 0, f"no tensors compensated with version {version} after the restart: {j['versions']}")
    print(f"compensator killed (pid {pid}), restarted as pid {new_pid}, the same calibration applied again "
          f"{applied:.1f} s after the kill; monitor: {m.group(1)}; recorder: gap of {j['missing']} tensors")


def case_monitor_names_dead_host(s):
    """kill -9 of every component of the mission host while the others stay alive: the monitor
    on the payload host names each of them gone, with its host, within 3 s (status heartbeats,
    not Fast DDS 2.9.1's liveliness), and none of the living ones; then the mission host's
    supervisor (held with SIGSTOP meanwhile) restarts them and the monitor reports it."""
    mission = s.launch("mission", "three-host/mission.xml")
    payload = s.launch("payload", "three-host/payload.xml")
    pc, _ = pid_of(mission, "compensation")
    pi, _ = pid_of(mission, "identification")
    for comp, host in (("compensation", "mission"), ("identification", "mission"), ("localisation", "payload")):
        payload.wait_log(rf"component=monitor event=component_appeared name={comp} host={host} ", 30)
    _, start = payload.wait_log(r"component=monitor event=component_appeared name=recorder host=payload ", 30)
    time.sleep(1.5)  # a few heartbeats of everyone
    launcher_pid = mission.p.pid
    os.kill(launcher_pid, signal.SIGSTOP)
    t0 = time.monotonic()
    os.kill(pc, signal.SIGKILL)
    os.kill(pi, signal.SIGKILL)
    try:
        seen = {}
        for comp in ("compensation", "identification"):
            m, _ = payload.wait_log(rf"component=monitor event=component_gone name={comp} host=mission pid=\d+", 5, start)
            seen[comp] = time.monotonic() - t0
        for comp, t in seen.items():
            check(t <= 3.0, f"{comp} named gone {t:.2f} s after kill -9 (goal 3 s)")
        # The other host's components are alive and not reported gone.
        for line in payload.lines[start:]:
            check(not re.search(r"event=component_gone name=(localisation|recorder)", line), f"false alarm: {line}")
        # A dependent component (the localiser, which consumes the compensator's tensors) names it too.
        payload.wait_log(r"component=localisation event=peer_gone name=compensation host=mission", 3, start)
    finally:
        os.kill(launcher_pid, signal.SIGCONT)
    mission.wait_log(r"event=component_restarting name=compensation host=mission", 10)
    payload.wait_log(r"component=monitor event=component_(restarted|returned) name=compensation host=mission", 20, start)
    print(f"mission host's components named gone after {seen['compensation']:.2f} s and "
          f"{seen['identification']:.2f} s (others alive), then restarted")


def extra_manifest(s, file, host, components):
    """A host manifest of the test's own (multicast discovery, the source tree's QoS file) with
    the given <component> elements, in the work folder; returns its path."""
    path = os.path.join(s.work, file)
    with open(path, "w") as f:
        f.write(f"""<?xml version="1.0"?>
<magtensor_host name="{host}">
  <dds domain="0" qos_file="{os.path.join(s.src, 'deploy', 'qos', 'magtensor.xml')}"/>
  <discovery mode="multicast"/>{components}
</magtensor_host>
""")
    return path


def arrival_gaps(csv_path, t0_ns, t1_ns):
    """Largest gap between consecutive tensor arrivals (received_ns, this kernel's wall clock)
    at a recorder, over the arrivals inside [t0_ns, t1_ns] plus the one just before t0."""
    import csv
    with open(csv_path, newline="") as f:
        arrivals = sorted(int(r["received_ns"]) for r in csv.DictReader(f))
    inside = [t for t in arrivals if t0_ns <= t <= t1_ns]
    before = [t for t in arrivals if t < t0_ns]
    check(len(inside) > 0, f"{csv_path}: no tensor arrived between the cut and the restore")
    seq = before[-1:] + inside
    return max(b - a for a, b in zip(seq, seq[1:])) / 1e9, len(inside)


def case_link_cut(s):
    """The payload host's link cut for 10 s and restored: the mission host's components name the
    payload host's components lost and back (with the host), the payload host's monitor names
    the mission host's back, nobody is restarted, and the cut host recovers by itself. A
    recorder on the sensor host (a healthy host, tensors over the network from the mission
    host) sees no gap above two sample periods while the payload host is cut off: no writer
    waits for the unreachable readers (issue 8's data path)."""
    mission = s.launch("mission", "three-host/mission.xml")
    payload = s.launch("payload", "three-host/payload.xml")
    deploy = os.path.join(s.src, "deploy")
    manifest = extra_manifest(s, "sensor-recorder.xml", "sensor", f"""
  <component name="recorder-sensor" config="{deploy}/config/recorder.xml">
    <arg value="--scenario"/><arg value="{deploy}/scenarios/paper.xml"/>
    <arg value="--out"/><arg value="sensor-tensors.csv"/>
    <arg value="--timeout-ms"/><arg value="600000"/>
  </component>""")
    watcher = s.launch("sensor", manifest, name="sensor-recorder")
    payload.wait_log(r"event=component_started name=localisation", 20)
    watcher.wait_log(r"event=component_started name=recorder-sensor", 20)
    sensor = s.launch("sensor", "three-host/sensor.xml")
    _, i = mission.wait_log(r"component=compensation event=calibration_applied version=\d+ ", 90)
    time.sleep(2)
    s.net.cut("payload")
    cut_at = time.monotonic()
    cut_ns = time.time_ns()
    # The mission host's components name the payload host's components as gone.
    m, _ = mission.wait_log(r"component=compensation event=peer_gone name=(localisation|recorder|monitor) host=payload", 6, i)
    lost_after = time.monotonic() - cut_at
    time.sleep(max(0.0, 10 - (time.monotonic() - cut_at)))
    restore_ns = time.time_ns()
    s.net.restore("payload")
    restored_at = time.monotonic()
    mission.wait_log(r"component=compensation event=peer_returned name=(localisation|recorder|monitor) host=payload", 20, i)
    back_after = time.monotonic() - restored_at
    payload.wait_log(r"component=monitor event=component_returned name=compensation host=mission", 20)
    check(sensor.wait_exit(150) == 0, f"sensor host failed; log {sensor.log_path}")
    # Nobody on the surviving hosts was restarted, and neither was anybody on the cut host.
    for p in (mission, payload, sensor):
        for line in p.lines:
            check("event=component_died" not in line, f"{p.name}: {line}")
    payload.p.send_signal(signal.SIGTERM)
    check(payload.wait_exit(30) == 0, f"payload host did not stop cleanly; log {payload.log_path}")
    j = recorder_json(payload)
    check(j["distinct_sequences"] > 0, f"payload recorded nothing: {j}")
    watcher.p.send_signal(signal.SIGTERM)
    check(watcher.wait_exit(30) == 0, f"sensor-side recorder did not stop cleanly; log {watcher.log_path}")
    import xml.etree.ElementTree as ET
    period = 1.0 / float(ET.parse(os.path.join(deploy, "scenarios", "paper.xml")).getroot().find("sample_rate").text)
    gap, n = arrival_gaps(os.path.join(s.work, "sensor", "sensor-tensors.csv"), cut_ns, restore_ns)
    check(gap <= 2 * period, f"healthy host's tensors stalled {gap:.3f} s (> 2 periods) while the payload host was cut off")
    print(f"payload cut 10 s: named lost by the mission host after {lost_after:.1f} s, back {back_after:.1f} s "
          f"after the link returned; payload recorder {j['distinct_sequences']}/650 distinct, missing {j['missing']}; "
          f"sensor-host recorder during the cut: {n} tensors, longest gap {gap * 1000:.0f} ms (limit {2 * period * 1000:.0f})")


def case_late_host_calibration(s):
    """The payload host starts after the calibration was published: its localiser and recorder
    receive the current calibration (TRANSIENT_LOCAL across hosts) without any request."""
    mission = s.launch("mission", "three-host/mission.xml")
    mission.wait_log(r"event=component_started name=identification host=mission", 20)
    sensor = s.launch("sensor", "three-host/sensor.xml")
    m, _ = mission.wait_log(r"component=identification event=calibration_published version=(\d+) method=sensor-level", 90)
    version = m.group(1)
    payload = s.launch("payload", "three-host/payload.xml")
    t0 = time.monotonic()
    payload.wait_log(rf"component=localisation event=calibration_applied version={version} ", 30)
    payload.wait_log(rf"component=recorder event=calibration_received version={version} method=sensor-level", 30)
    got = time.monotonic() - t0
    check(sensor.p.poll() is None or sensor.p.returncode == 0, f"sensor host failed; log {sensor.log_path}")
    print(f"late payload host got calibration {version} (sensor-level) {got:.1f} s after its launcher started")


def case_cut_during_manoeuvre(s):
    """The mission host (identifier) cut off for 10 s in the middle of the manoeuvre: the
    identifier reports the broken segment and publishes no calibration from it; the
    compensator applies none."""
    mission = s.launch("mission", "three-host/mission.xml")
    payload = s.launch("payload", "three-host/payload.xml")
    payload.wait_log(r"event=component_started name=localisation", 20)
    sensor = s.launch("sensor", "three-host/sensor.xml")
    sensor.wait_log(r"component=acquisition event=readers_matched", 60)
    time.sleep(10)  # 100 of the manoeuvre's 400 samples
    s.net.cut("mission")
    time.sleep(10)
    s.net.restore("mission")
    m, _ = mission.wait_log(r"component=identification event=segment_broken detail=\"?(manoeuvre: broken segment \([^)]*\))", 120)
    check(sensor.wait_exit(150) == 0, f"sensor host failed; log {sensor.log_path}")
    time.sleep(3)  # anything the identifier would still do
    for line in mission.lines:
        check("event=calibration_published" not in line, f"calibration from a broken segment: {line}")
        check("component=compensation event=calibration_applied" not in line, f"applied: {line}")
    print(f"cut during the manoeuvre: identifier reported {m.group(1)}, published nothing")


def case_identifier_swap(s):
    """The identifier on the mission host stopped, another method's identifier started on the
    payload host: the compensator (mission, not restarted) applies the new calibration."""
    mission = s.launch("mission", "three-host/mission.xml")
    comp_pid, _ = pid_of(mission, "compensation")
    ident_pid, _ = pid_of(mission, "identification")
    sensor = s.launch("sensor", "three-host/sensor.xml")
    m, _ = mission.wait_log(r"component=compensation event=calibration_applied version=(\d+) method=sensor-level", 90)
    first = int(m.group(1))
    os.kill(ident_pid, signal.SIGTERM)  # stopped, not failed: its supervisor leaves it stopped
    mission.wait_log(rf"event=component_exited name=identification host=mission pid={ident_pid} .*restart=no", 10)
    check(sensor.wait_exit(60) == 0, f"sensor host failed; log {sensor.log_path}")
    # Another method on another computer: a manifest of its own.
    deploy = os.path.join(s.src, "deploy")
    manifest = extra_manifest(s, "payload-identifier.xml", "payload", f"""
  <component name="identification-uf" config="{deploy}/config/identification-uniform-field.xml"/>""")
    other = s.launch("payload", manifest, name="payload-identifier")
    other.wait_log(r"component=identification-uf event=identifier_ready", 20)
    sensor2 = s.launch("sensor", "three-host/sensor.xml", name="sensor-2")  # the next manoeuvre
    m, _ = mission.wait_log(r"component=compensation event=calibration_applied version=(\d+) method=uniform-field "
                            r"kind=\S+ identifier=identification-uf ", 90)
    check(int(m.group(1)) > first, f"new calibration has version {m.group(1)}, not above the {first} in use")
    for line in mission.lines:
        check(not re.search(r"event=component_(died|restarting) name=compensation", line), f"compensator restarted: {line}")
    check(sensor2.p.poll() is None or sensor2.p.returncode == 0, f"second sensor run failed; log {sensor2.log_path}")
    print(f"identifier swapped across hosts: compensator pid {comp_pid} applied uniform-field version {m.group(1)} (above {first})")


def case_demo(s):
    """Not a test: the three-host example for a newcomer."""
    run_pipeline(s, {"multicast": "three-host", "unicast": "three-host-unicast",
                     "server": "three-host-server"}[s.opts.discovery], s.opts.discovery)
    print(f"logs of each host: {s.work}/<host>.log; payload's recorded tensors: {s.work}/payload/payload-tensors.csv")


CASES = {
    "pipeline_multicast": case_pipeline_multicast,
    "pipeline_unicast": case_pipeline_unicast,
    "pipeline_discovery_server": case_pipeline_discovery_server,
    "kill_compensator": case_kill_compensator,
    "monitor_names_dead_host": case_monitor_names_dead_host,
    "link_cut": case_link_cut,
    "late_host_calibration": case_late_host_calibration,
    "cut_during_manoeuvre": case_cut_during_manoeuvre,
    "identifier_swap": case_identifier_swap,
    "demo": case_demo,
}


def can_make_namespaces():
    if os.geteuid() != 0:
        return "not root"
    for tool in ("ip", "unshare"):
        if subprocess.run(["sh", "-c", f"command -v {tool}"], stdout=subprocess.DEVNULL).returncode != 0:
            return f"no '{tool}' program"
    probe = f"{PREFIX}{os.getpid()}-probe"
    r = subprocess.run(["ip", "netns", "add", probe], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        return f"'ip netns add' refused: {r.stderr.strip()}"
    r = subprocess.run(["ip", "netns", "exec", probe, "unshare", "--mount", "--propagation", "private", "sh", "-c",
                        "mount -t tmpfs tmpfs /dev/shm"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    subprocess.run(["ip", "netns", "del", probe])
    if r.returncode != 0:
        return f"cannot mount a private /dev/shm in a namespace: {r.stderr.strip()}"
    return None


def prepare(opts):
    why = can_make_namespaces()
    if why:
        print(f"SKIPPED: multi-host test needs network namespaces: {why}")
        return SKIP
    remove_stale()
    return None


def main():
    return mp_harness.run_cases(CASES, Session, domain=False, prepare=prepare, extra_args=[
        (("--discovery",), dict(default="multicast", choices=["multicast", "unicast", "server"]))])


if __name__ == "__main__":
    sys.exit(main())

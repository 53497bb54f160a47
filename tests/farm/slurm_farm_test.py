#!/usr/bin/env python3
"""`twopass farm slurm` against a real one-node Slurm cluster that this test starts itself.

munged, slurmctld and slurmd run on localhost from a config in a temporary folder the test
owns (SLURM_CONF), on ports found free at start, with proctrack/linuxproc and task/none: no
systemd, no cgroups. A six-frame batch (two frames per array task) is submitted, one task is
cancelled with scancel in the middle of a frame, the same command is submitted again, and
then every frame must be there, bit-identical (every channel, idiff -fail 0) to a one-machine
`twopass render --pass1 SOLUTION --frames F` of it, with no partial or temporary file left.

Where the daemons cannot start (not root, packages missing, munged refusing) the test exits
77, which ctest reports as skipped (SKIP_RETURN_CODE), printing the reason. Every daemon it
started is stopped on the way out, failure or not, and nothing else is touched: the daemons
also get SIGKILL should this script itself be killed (PR_SET_PDEATHSIG).

usage: slurm_farm_test.py TWOPASS SCENE
"""
import ctypes
import os
import pwd
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

SKIP = 77
FRAMES = [1, 2, 3, 4, 5, 6]
CHUNK = 2
CANCELLED_TASK = 1  # renders frames 3 and 4; cancelled once frame 4 has started
# Small, but a frame lasts long enough (0.3 s on one idle core, longer under load) for scancel
# to land inside it: it lands within a few hundredths of a second of frame 4's first line.
RENDER = ["--method", "final", "--spp", "64", "--resolution", "128x96"]
PASS1 = ["--particles", "20000"]


class Skip(Exception):
    pass


def die_with_parent():
    """In the daemon, before exec: SIGKILL when the test process ends, however it ends."""
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(what, condition, seconds, every=0.1):
    """Polls `condition` until it holds; False after `seconds` (a bound against hangs, not a measure)."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(every)
    print(f"timed out waiting for {what}")
    return False


def tail(path, lines=15):
    try:
        with open(path, errors="replace") as f:
            return "".join(f.readlines()[-lines:])
    except OSError as error:
        return f"({error})"


class Cluster:
    """munged, slurmctld and slurmd of this test only, in `root`."""

    def __init__(self, root):
        self.root = root
        self.daemons = []  # (name, Popen)
        self.env = {k: v for k, v in os.environ.items() if not k.startswith("SLURM_")}
        self.env["SLURM_CONF"] = os.path.join(root, "slurm.conf")

    def start(self):
        if os.geteuid() != 0:
            raise Skip("not root: slurmd must run as root to start jobs")
        for tool in ["munged", "mungekey", "munge", "unmunge", "slurmctld", "slurmd", "sbatch", "sinfo", "squeue",
                     "scancel", "scontrol", "idiff"]:
            if not shutil.which(tool, path=os.environ.get("PATH", "") + ":/usr/sbin:/sbin"):
                raise Skip(f"{tool} not installed (scripts/setup.sh installs slurm-wlm, munge and openimageio-tools)")
        try:
            munge_user = pwd.getpwnam("munge")
        except KeyError:
            raise Skip("no munge user (the munge package makes it)")
        self.start_munge(munge_user)
        self.start_slurm()

    def start_munge(self, user):
        folder = os.path.join(self.root, "munge")
        os.mkdir(folder, 0o755)  # munged wants its socket's folder open to all, its files its own
        os.chown(folder, user.pw_uid, user.pw_gid)
        self.socket = os.path.join(folder, "munge.socket")
        key = os.path.join(folder, "munge.key")
        as_munge = dict(user=user.pw_uid, group=user.pw_gid, extra_groups=[])
        made = subprocess.run([shutil.which("mungekey", path="/usr/sbin:/usr/bin"), "--create", "--keyfile", key],
                              capture_output=True, text=True, **as_munge)
        if made.returncode != 0:
            raise Skip(f"mungekey refused: {made.stderr.strip()}")
        log = os.path.join(folder, "munged.log")
        self.launch("munged", [shutil.which("munged", path="/usr/sbin:/usr/bin"), "--foreground",
                               f"--socket={self.socket}", f"--key-file={key}", f"--log-file={log}",
                               f"--pid-file={folder}/munged.pid", f"--seed-file={folder}/munged.seed"],
                    os.path.join(folder, "munged.out"), **as_munge)

        def works():
            encode = subprocess.run(["munge", "-n", "-S", self.socket], capture_output=True)
            return encode.returncode == 0 and subprocess.run(
                ["unmunge", "-S", self.socket], input=encode.stdout, capture_output=True).returncode == 0
        if not wait_for("munged", works, 15):
            raise Skip("munged did not start: " + tail(log, 3) + tail(os.path.join(folder, "munged.out"), 3))

    def start_slurm(self):
        r = self.root
        for folder in ["state", "spool", "log"]:
            os.mkdir(os.path.join(r, folder))
        ports = set()
        while len(ports) < 2:
            ports.add(free_port())
        controller, node = sorted(ports)
        with open(self.env["SLURM_CONF"], "w") as f:
            f.write(f"""# A one-node cluster for tests/farm/slurm_farm_test.py (no systemd, no cgroups).
ClusterName=twopasstest
SlurmctldHost=localhost
SlurmctldPort={controller}
SlurmdPort={node}
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={self.socket}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
MpiDefault=none
StateSaveLocation={r}/state
SlurmdSpoolDir={r}/spool
SlurmctldPidFile={r}/slurmctld.pid
SlurmdPidFile={r}/slurmd.pid
SlurmctldLogFile={r}/log/slurmctld.log
SlurmdLogFile={r}/log/slurmd.log
ReturnToService=2
KillWait=5
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
""")
        self.launch("slurmctld", [shutil.which("slurmctld", path="/usr/sbin:/usr/bin"), "-D"],
                    os.path.join(r, "log", "slurmctld.out"))
        self.launch("slurmd", [shutil.which("slurmd", path="/usr/sbin:/usr/bin"), "-D", "-N", "localhost"],
                    os.path.join(r, "log", "slurmd.out"))

        def idle():
            state = self.run(["sinfo", "-h", "-o", "%T"])
            return state.returncode == 0 and state.stdout.strip() == "idle"
        if not wait_for("the node to be idle", idle, 30):
            raise Skip("the Slurm daemons did not come up: " + tail(os.path.join(r, "log", "slurmctld.log"), 3) +
                       tail(os.path.join(r, "log", "slurmd.log"), 3))

    def launch(self, name, command, log, **credentials):
        with open(log, "w") as out:
            process = subprocess.Popen(command, stdout=out, stderr=subprocess.STDOUT, env=self.env,
                                       stdin=subprocess.DEVNULL, preexec_fn=die_with_parent, **credentials)
        self.daemons.append((name, process))
        time.sleep(0.2)
        if process.poll() is not None:
            raise Skip(f"{name} exited at once ({process.returncode}): " + tail(log, 5))

    def run(self, command, **kw):
        return subprocess.run(command, env=self.env, capture_output=True, text=True, **kw)

    def queue_empty(self):
        jobs = self.run(["squeue", "-h", "-o", "%i"])
        return jobs.returncode == 0 and jobs.stdout.strip() == ""

    def stop(self):
        """Cancels this cluster's jobs, then ends its daemons, newest first."""
        if self.daemons and any(p.poll() is None for n, p in self.daemons if n == "slurmctld"):
            self.run(["scancel", "--full", "--user=root"], timeout=10)
            wait_for("cancelled jobs to end", self.queue_empty, 10)
        for name, process in reversed(self.daemons):
            if process.poll() is None:
                process.terminate()
                try:
                    process.wait(10)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()


def farm_command(twopass, scene, out, shared):
    return [twopass, "farm", "slurm", scene, "--frames", "1-6", "--chunk", str(CHUNK), "-o",
            os.path.join(out, "cornell.####.exr"), "--shared", shared, "--time-limit", "5"] + RENDER + PASS1


def frame_name(frame):
    return f"cornell.{frame:04d}.exr"


def job_id(pattern, text):
    found = re.search(pattern, text, re.M)
    if not found:
        raise AssertionError(f"no '{pattern}' in the farm's output:\n{text}")
    return found.group(1)


def job_states(cluster, job):
    """{array task id (None for a plain job): (JobState, ExitCode)} of `job`, while slurmctld remembers it."""
    shown = cluster.run(["scontrol", "-o", "show", "job", job]).stdout
    states = {}
    for record in shown.splitlines():
        fields = dict(item.split("=", 1) for item in record.split() if "=" in item)
        task = fields.get("ArrayTaskId")
        states[int(task) if task and task.isdigit() else None] = (fields.get("JobState"), fields.get("ExitCode"))
    return states


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def run_test(cluster, twopass, scene):
    root = cluster.root
    out, shared, reference = (os.path.join(root, name) for name in ["frames", "shared", "reference"])
    os.mkdir(out)
    os.mkdir(reference)
    command = farm_command(twopass, scene, out, shared)
    started = time.monotonic()

    first = cluster.run(command, cwd=root)
    check(first.returncode == 0, f"farm failed ({first.returncode}):\n{first.stdout}{first.stderr}")
    print("first submission:\n" + first.stdout, end="")
    pass1_job = job_id(r"^pass1 job (\d+)", first.stdout)
    frames_job = job_id(r"^frames job (\d+)", first.stdout)

    # Cancelled once the task's second frame (4) has started: frame 3 done, frame 4 under way.
    log = os.path.join(shared, "logs", f"cornell-box.frames-{frames_job}_{CANCELLED_TASK}.log")
    check(wait_for("frame 4 to start", lambda: 'frame 4, camera' in tail(log, 50), 60, 0.02), "frame 4 never started:\n" +
          tail(log))
    cancelled = cluster.run(["scancel", f"{frames_job}_{CANCELLED_TASK}"])
    check(cancelled.returncode == 0, f"scancel failed: {cancelled.stderr}")
    check(wait_for("the batch to end", cluster.queue_empty, 90), "the first batch did not end")
    # Every twopass run under Slurm ended well (a sanitizer finding would end one with another code),
    # and the cancelled one as twopass ends on SIGTERM: exit code 3, interrupted (not killed by a signal).
    states = {**{("pass1", t): v for t, v in job_states(cluster, pass1_job).items()},
              **{("frames", t): v for t, v in job_states(cluster, frames_job).items()}}
    print(f"first batch: {states}; the cancelled task's log ends:")
    print(tail(log, 4), end="")
    expected = {("pass1", None): ("COMPLETED", "0:0"), ("frames", CANCELLED_TASK): ("CANCELLED", "3:0")}
    for task in range(len(FRAMES) // CHUNK):
        expected.setdefault(("frames", task), ("COMPLETED", "0:0"))
    check(states == expected, f"job states {states}, expected {expected}")
    check("frame 4 interrupted: not written" in tail(log, 50), "the cancelled task did not stop frame 4:\n" + tail(log))
    left = sorted(os.listdir(out))
    print(f"after the cancel: {left}")
    check(frame_name(3) in left and frame_name(4) not in left, f"expected frame 3 and not frame 4: {left}")
    check(all(not name.startswith(".") for name in left), f"temporary files left by the cancel: {left}")

    second = cluster.run(command, cwd=root)
    check(second.returncode == 0, f"second farm failed ({second.returncode}):\n{second.stdout}{second.stderr}")
    print("second submission:\n" + second.stdout, end="")
    check(re.search(r"^pass1: .* exists", second.stdout, re.M), "the second submission computed pass 1 again")
    again = job_id(r"^frames job (\d+)", second.stdout)
    check(wait_for("the second batch to end", cluster.queue_empty, 90), "the second batch did not end")
    states = job_states(cluster, again)
    check(states == {t: ("COMPLETED", "0:0") for t in range(len(FRAMES) // CHUNK)}, f"second batch: {states}")
    resumed = tail(os.path.join(shared, "logs", f"cornell-box.frames-{again}_{CANCELLED_TASK}.log"), 50)
    check("1 of 2 frames are already rendered: skipped" in resumed, "the resumed task did not skip frame 3:\n" + resumed)
    farm_seconds = time.monotonic() - started

    check(sorted(os.listdir(out)) == [frame_name(f) for f in FRAMES], f"frames: {sorted(os.listdir(out))}")
    solutions = [name for name in os.listdir(shared) if name.endswith(".tp1")]
    check(len(solutions) == 1 and not solutions[0].startswith("."), f"solution files: {os.listdir(shared)}")
    check(all(not name.startswith(".") for name in os.listdir(shared)), f"temporaries: {os.listdir(shared)}")
    solution = os.path.join(shared, solutions[0])
    for frame in FRAMES:
        one = subprocess.run([twopass, "render", scene, "--pass1", solution, "--frames", str(frame), "--quiet", "-o",
                              os.path.join(reference, "cornell.####.exr")] + RENDER, capture_output=True, text=True)
        check(one.returncode == 0, f"reference render of frame {frame} failed:\n{one.stderr}")
        same = subprocess.run(["idiff", "-fail", "0", "-warn", "0", os.path.join(out, frame_name(frame)),
                               os.path.join(reference, frame_name(frame))], capture_output=True, text=True)
        check(same.returncode == 0, f"frame {frame} differs from its one-machine render:\n{same.stdout}")
    differ = subprocess.run(["idiff", "-fail", "0", "-warn", "0", os.path.join(out, frame_name(1)),
                             os.path.join(out, frame_name(2))], capture_output=True, text=True)
    check(differ.returncode != 0, "frames 1 and 2 are identical: the comparison would pass anything")
    print(f"farm part {farm_seconds:.1f} s, the six one-machine renders and comparisons "
          f"{time.monotonic() - started - farm_seconds:.1f} s: every frame bit-identical to its one-machine render")


def main():
    if len(sys.argv) != 3:
        print(__doc__.strip().splitlines()[-1])
        return 2
    twopass, scene = (os.path.abspath(a) for a in sys.argv[1:])
    started = time.monotonic()
    root = tempfile.mkdtemp(prefix="twopass-farm-test.")
    os.chmod(root, 0o755)
    cluster = Cluster(root)
    code = 1
    try:
        cluster.start()
        print(f"cluster up in {time.monotonic() - started:.1f} s ({root})")
        run_test(cluster, twopass, scene)
        code = 0
    except Skip as reason:
        print(f"SKIPPED: {reason}")
        code = SKIP
    except AssertionError as failure:
        print(f"FAILED: {failure}")
        for log in ["slurmctld.log", "slurmd.log"]:
            print(f"--- {log}:\n{tail(os.path.join(root, 'log', log))}")
    finally:
        cluster.stop()
    if code == 0:
        shutil.rmtree(root, ignore_errors=True)
        print(f"PASSED in {time.monotonic() - started:.1f} s")
    elif code != SKIP:
        print(f"(the cluster's folder is kept: {root})")
    else:
        shutil.rmtree(root, ignore_errors=True)
    return code


if __name__ == "__main__":
    sys.exit(main())

"""A one-node Slurm cluster for tests, from Debian's slurm-wlm and munge, everything below
one folder: a munge key and munged on its own socket, a generated slurm.conf (this node's
real CPUs and memory as `slurmd -C` measures them, free ports, fake GPUs so that `--gres` is
honoured), slurmctld and slurmd in the foreground (-D) as children of the caller, for the
invoking user. `stop()` cancels the jobs and ends the daemons; the kernel ends them too
(SIGTERM) if the caller dies first.
"""
import ctypes
import os
import pwd
import re
import signal
import socket
import subprocess
import sys
import time

TOOLS = ["munged", "mungekey", "slurmctld", "slurmd", "sbatch", "squeue", "scancel", "scontrol", "sinfo"]


def fail(message):
    print("FAIL: " + message, file=sys.stderr)
    sys.exit(1)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def die_with_parent():
    # The daemons get SIGTERM when this script ends in any way, a kill -9 included.
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


class Cluster:
    """munged, slurmctld and slurmd under `root`, for the invoking user, with `gpus` fake GPUs
    and up to `tasks_per_cpu` tasks sharing a CPU (so that two arrays run at once)."""

    def __init__(self, root, gpus=8, tasks_per_cpu=4):
        self.root = root
        self.gpus, self.tasks_per_cpu = gpus, tasks_per_cpu
        self.procs = []
        self.env = dict(os.environ, SLURM_CONF=os.path.join(root, "slurm.conf"))

    def path(self, *parts):
        return os.path.join(self.root, *parts)

    def spawn(self, name, argv):
        log = open(self.path("log", name + ".out"), "w")
        self.procs.append((name, subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=self.env,
                                                  preexec_fn=die_with_parent)))

    def start(self):
        user = pwd.getpwuid(os.getuid()).pw_name
        # munged refuses a key folder others can read and a socket folder they cannot enter.
        for d, mode in (("munge-key", 0o700), ("munge-run", 0o755), ("state", 0o755), ("spool", 0o755),
                        ("log", 0o755), ("fake-gpus", 0o755)):
            os.makedirs(self.path(d))
            os.chmod(self.path(d), mode)
        os.chmod(self.root, 0o755)
        subprocess.run(["mungekey", "--create", "--keyfile", self.path("munge-key", "munge.key")], check=True)
        socket_path = self.path("munge-run", "munge.socket")
        self.spawn("munged", ["munged", "--foreground", "--socket", socket_path,
                              "--key-file", self.path("munge-key", "munge.key"),
                              "--log-file", self.path("log", "munged.log"),
                              "--pid-file", self.path("munge-run", "munged.pid"),
                              "--seed-file", self.path("munge-key", "munged.seed")])
        self.wait_for(lambda: os.path.exists(socket_path), "munged's socket")
        # The node as slurmd itself measures it (CPUs, sockets, cores, threads, memory).
        node = subprocess.run(["slurmd", "-C"], capture_output=True, text=True, check=True).stdout.split("\n")[0]
        hw = dict(kv.split("=", 1) for kv in node.split())
        hostname = hw.pop("NodeName")
        # Fake GPUs: Slurm wants a device file per GPU; links to /dev/null serve (no cgroups here).
        gpus = self.gpus
        for i in range(gpus):
            os.symlink("/dev/null", self.path("fake-gpus", "gpu%d" % i))
        with open(self.path("gres.conf"), "w") as f:
            f.write("NodeName=%s Name=gpu File=%s\n" % (hostname, self.path("fake-gpus", "gpu[0-%d]" % (gpus - 1))))
        ctld_port, d_port = free_port(), free_port()
        while d_port == ctld_port:
            d_port = free_port()
        conf = {
            "ClusterName": "longstream-test", "SlurmctldHost": "%s(127.0.0.1)" % hostname,
            "SlurmUser": user, "SlurmdUser": user, "SlurmctldPort": ctld_port, "SlurmdPort": d_port,
            "AuthType": "auth/munge", "CredType": "cred/munge", "AuthInfo": "socket=" + socket_path,
            "StateSaveLocation": self.path("state"), "SlurmdSpoolDir": self.path("spool"),
            "SlurmctldPidFile": self.path("slurmctld.pid"), "SlurmdPidFile": self.path("slurmd.pid"),
            "SlurmctldLogFile": self.path("log", "slurmctld.log"), "SlurmdLogFile": self.path("log", "slurmd.log"),
            "ProctrackType": "proctrack/linuxproc", "TaskPlugin": "task/none", "MpiDefault": "none",
            "SelectType": "select/cons_tres", "SelectTypeParameters": "CR_CPU", "SchedulerType": "sched/builtin",
            "AccountingStorageType": "accounting_storage/none", "JobCompType": "jobcomp/none",
            "JobAcctGatherType": "jobacct_gather/none", "MailProg": "/bin/true", "ReturnToService": 2,
            # Time for a cancelled run to stop its workers and release their claims.
            "KillWait": 30, "MinJobAge": 3600, "GresTypes": "gpu",
        }
        with open(self.path("slurm.conf"), "w") as f:
            for k, v in conf.items():
                f.write("%s=%s\n" % (k, v))
            f.write("NodeName=%s NodeAddr=127.0.0.1 %s Gres=gpu:%d State=UNKNOWN\n" %
                    (hostname, " ".join("%s=%s" % kv for kv in hw.items() if kv[0] != "UpTime"), gpus))
            f.write("PartitionName=test Nodes=%s Default=YES MaxTime=INFINITE State=UP OverSubscribe=FORCE:%d\n" %
                    (hostname, self.tasks_per_cpu))
        self.spawn("slurmctld", ["slurmctld", "-D", "-f", self.path("slurm.conf")])
        self.spawn("slurmd", ["slurmd", "-D", "-f", self.path("slurm.conf")])
        self.wait_for(lambda: self.slurm("sinfo", "-h", "-o", "%T", check=False).strip() == "idle", "an idle node")

    def wait_for(self, ready, what, timeout=60):
        end = time.time() + timeout
        while time.time() < end:
            for name, p in self.procs:
                if p.poll() is not None:
                    fail("%s exited (%s) while waiting for %s: %s" % (name, p.returncode, what,
                                                                     self.tail(self.path("log", name + ".out"))))
            if ready():
                return
            time.sleep(0.2)
        fail("timed out waiting for %s (logs in %s)" % (what, self.path("log")))

    def tail(self, path):
        try:
            with open(path) as f:
                return " | ".join(f.read().strip().split("\n")[-5:])
        except OSError:
            return "(no log)"

    def slurm(self, *argv, check=True, env=None):
        r = subprocess.run(list(argv), capture_output=True, text=True, env=env or self.env)
        if check and r.returncode != 0:
            fail("%s: exit %d: %s" % (" ".join(argv), r.returncode, r.stderr.strip()))
        return r.stdout

    def stop(self):
        # Jobs first (their steps are not children of slurmd's foreground process alone).
        self.slurm("scancel", "--user", pwd.getpwuid(os.getuid()).pw_name, check=False)
        if any(p.poll() is None for _, p in self.procs):
            end = time.time() + 20
            while time.time() < end and self.slurm("squeue", "-h", check=False).strip():
                time.sleep(0.3)
        for name, p in reversed(self.procs):
            if p.poll() is None:
                p.terminate()
                try:
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()


def job_states(cluster, job):
    """{array task id: JobState} of an array job (scontrol keeps finished jobs for MinJobAge)."""
    out = cluster.slurm("scontrol", "-o", "show", "job", str(job), check=False)
    states = {}
    for line in out.strip().split("\n"):
        task = re.search(r"\bArrayTaskId=(\S+)", line)
        state = re.search(r"\bJobState=(\S+)", line)
        if task and state:
            states[task.group(1)] = state.group(1)
    return states


def wait_job(cluster, job, timeout=240):
    end = time.time() + timeout
    while time.time() < end:
        states = job_states(cluster, job)
        if states and all(s not in ("PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "SUSPENDED")
                          for s in states.values()):
            return states
        time.sleep(0.5)
    fail("job %s did not finish in %d s: %s" % (job, timeout, job_states(cluster, job)))

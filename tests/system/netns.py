"""A private network namespace for multicast LCM tests (DESIGN.md section 4): made by the
test, loopback up with a multicast route, removed afterwards. Never multicast from the host."""
import contextlib
import os
import subprocess


@contextlib.contextmanager
def private_netns(tag):
    name = f"vine-{tag}-{os.getpid()}"
    subprocess.run(["ip", "netns", "add", name], check=True)
    try:
        subprocess.run(["ip", "-n", name, "link", "set", "lo", "up"], check=True)
        subprocess.run(["ip", "-n", name, "route", "add", "224.0.0.0/4", "dev", "lo"], check=True)
        yield name
    finally:
        subprocess.run(["ip", "netns", "delete", name], check=False)


def in_netns(name, argv):
    return ["ip", "netns", "exec", name] + list(argv)


def run_test_in_netns(tag, script, inner, timeout_s=120):
    """The main() of a multi-process test: `script BUILD SOURCE [ARGS]` re-runs itself with
    --inner (and ARGS) inside a fresh private namespace; there it calls inner(build_dir,
    source_dir)."""
    import sys
    build_dir, source_dir = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    if len(sys.argv) > 3 and sys.argv[3] == "--inner":
        return inner(build_dir, source_dir)
    with private_netns(tag) as ns:
        subprocess.run(in_netns(ns, [sys.executable, os.path.abspath(script), build_dir, source_dir, "--inner"] + sys.argv[3:]),
                       check=True, timeout=timeout_s)


def import_lcm_types(source_dir):
    """Generates the Python bindings of lcmtypes/*.lcm with lcm-gen into a temporary folder
    and puts it on sys.path, so tests can `from vine_lcm import ...`."""
    import sys
    import tempfile
    out_dir = tempfile.mkdtemp(prefix="vine_lcm_py_")
    lcm_gen = os.path.join(os.path.dirname(sys.executable), "lcm-gen")
    lcm_dir = os.path.join(source_dir, "lcmtypes")
    files = [os.path.join(lcm_dir, f) for f in sorted(os.listdir(lcm_dir)) if f.endswith(".lcm")]
    subprocess.run([lcm_gen, "--python", "--ppath", out_dir] + files, check=True)
    sys.path.insert(0, out_dir)


def children_named(parent_pid, name):
    """Pids of the direct children of `parent_pid` whose command name is `name` (from /proc:
    never another user's process of the same name on a shared machine)."""
    pids = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                stat = f.read()
        except OSError:
            continue
        comm = stat[stat.index("(") + 1:stat.rindex(")")]
        ppid = int(stat[stat.rindex(")") + 2:].split()[1])
        if ppid == parent_pid and comm == name[:15]:
            pids.append(int(entry))
    return pids

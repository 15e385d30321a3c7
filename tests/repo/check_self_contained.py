#!/usr/bin/env python3
"""Fails when a file of the repository refers to something outside the repository.

Usage: check_self_contained.py SOURCE_DIR [--self-test]

Files checked: `git ls-files` of SOURCE_DIR when it is a git checkout, else every file under it
except .git/, out/ and build trees (directories holding a CMakeCache.txt). Binary files (a NUL
byte in the first 8 KiB) are skipped, and so is tests/repo/ (this rule and its own examples).

A line is refused when it has
  1. the workplace folder beside a clone ("..", "/", then WORKPLACE below) or the identifier
     TONUS_ + WORKPLACE upper-cased (users never have that folder);
  2. a relative path that climbs out of the repository: a run of "../" longer than the depth of
     the file's own directory (a file at deploy/scripts/x may say "../..", not "../../..");
  3. an absolute path outside the FHS system tree. An absolute path here is "/name/..." (at
     least two components: a lone "/m" is a unit, "/chatter" a ROS name, "/x.yaml" a test
     placeholder) at the start of a token (line start, blank, quote, backtick, or one of
     ( [ { = , ; |), and not the continuation of a string built at run time ("+ \"/x/y\"",
     "dir.\"/x/y\"", "$dir/x/y", "${dir}/x/y", "<build>/x/y", "</tag>" are not absolute paths). Allowed first components: the FHS install and system
     directories bin boot dev etc lib lib64 opt proc run sbin sys tmp usr var (install
     destinations such as /usr/bin, /etc/tonus, /lib/systemd/system, and /dev/null, /tmp);
     "tonus" (ROS 2 graph names /tonus/<topic>, not files), also in a cell's namespace
     (/<cell>/tonus/<topic>, docs/dds.md "Cells"; not under a machine root like /home, /root,
     /work, /mnt, /media, /srv); "nonexistent" (tests that need a
     path that does not exist). Anything else (/work, /home, /root, /mnt, /media, /srv, ...) is
     a machine-specific location and is refused.
Prints every offending file:line with the reason; exit 1 if there is any, else 0.
"""
import os
import re
import subprocess
import sys

ALLOWED_ROOTS = {"bin", "boot", "dev", "etc", "lib", "lib64", "opt", "proc", "run", "sbin", "sys",
                 "tmp", "usr", "var", "tonus", "nonexistent"}
EXEMPT_DIR = "tests/repo/"
# Spelt in pieces so that this file does not itself name the folder it refuses.
WORKPLACE = "sha" + "red"
WORKPLACE_REF = "../" + WORKPLACE
SHARED = re.compile(re.escape(WORKPLACE_REF) + "|TONUS_" + WORKPLACE.upper())
CLIMB = re.compile(r"(?<![\w.])((?:\.\.(?:/|(?![\w.])))+)")
# "/" + a name, preceded by a token start; group 1 = the character before (or empty), 2 = root.
ABSOLUTE = re.compile(r"(^|[\s\"'`(\[{=,;|])/([A-Za-z0-9_][A-Za-z0-9_.+-]*)/[A-Za-z0-9_.{$<*%-]")
# A ROS 2 graph name of a Tonus topic in a cell: "/<cell>/tonus/..." (the cell is a ROS 2 name
# token), unless the first component is where machines keep files.
CELL_NAME = re.compile(r"/[A-Za-z_][A-Za-z0-9_]*/tonus/")
MACHINE_ROOTS = {"home", "root", "work", "mnt", "media", "srv"}


def tracked_files(root):
    try:
        out = subprocess.run(["git", "-C", root, "ls-files", "-z"], check=True,
                             capture_output=True).stdout
        return [p for p in out.decode().split("\0") if p]
    except (OSError, subprocess.CalledProcessError):
        pass
    files = []
    for dirpath, dirnames, filenames in os.walk(root):
        rel_dir = os.path.relpath(dirpath, root)
        dirnames[:] = [d for d in dirnames if d not in (".git", "out") and
                       not os.path.exists(os.path.join(dirpath, d, "CMakeCache.txt"))]
        files += [os.path.normpath(os.path.join(rel_dir, f)) for f in filenames]
    return files


def concatenated(previous_line, line, slash_index):
    """True when the '/' at slash_index starts a string literal appended to something else (the
    operator may end the previous line)."""
    if slash_index == 0 or line[slash_index - 1] not in "\"'":
        return False
    if slash_index >= 2 and (line[slash_index - 2].isalnum() or line[slash_index - 2] in "_}"):
        return True  # a closing quote: "$dir"/x/y
    before = line[:slash_index - 1].rstrip() or previous_line.rstrip()
    return before.endswith(("+", "/", "<<", ".", ")"))


def problems_in_line(rel_path, line, previous_line=""):
    found = []
    if SHARED.search(line):
        found.append(f"refers to {WORKPLACE_REF} (outside the repository)")
    depth = rel_path.count("/")  # directories between the repository root and the file
    for m in CLIMB.finditer(line):
        ups = m.group(1).count("..")
        if ups > depth:
            found.append("'%s' climbs %d levels from %s/, out of the repository" %
                         (m.group(1), ups, os.path.dirname(rel_path) or "."))
    for m in ABSOLUTE.finditer(line):
        slash = m.start() + len(m.group(1))
        root = m.group(2)
        if root in ALLOWED_ROOTS or concatenated(previous_line, line, slash):
            continue
        if root not in MACHINE_ROOTS and CELL_NAME.match(line, slash):
            continue
        found.append("absolute path '/%s...' outside the FHS system tree" % root)
    return found


def check(root):
    failures = []
    for rel in sorted(tracked_files(root)):
        if rel.startswith(EXEMPT_DIR):
            continue
        path = os.path.join(root, rel)
        try:
            with open(path, "rb") as f:
                data = f.read()
        except OSError as e:
            failures.append("%s: cannot open (%s)" % (rel, e.strerror))
            continue
        if b"\0" in data[:8192]:
            continue
        text = data.decode("utf-8", errors="replace")
        previous = ""
        for number, line in enumerate(text.splitlines(), 1):
            for problem in problems_in_line(rel, line, previous):
                failures.append("%s:%d: %s: %s" % (rel, number, problem, line.strip()[:120]))
            previous = line
    return failures


def self_test():
    """The rule itself, on lines it must refuse and lines it must accept."""
    refuse = [("README.md", f"see {WORKPLACE_REF}/docs/spec.md"),
              ("CMakeLists.txt", 'set(D "${CMAKE_SOURCE_DIR}/' + WORKPLACE_REF + '")'),
              ("tools/x.sh", f"cp /work/{WORKPLACE}/data/a.csv ."),
              ("docs/a.md", "data in `/home/me/tonus-data`"),
              ("deploy/scripts/x", 'tree="$here/../../.."'),
              ("a.cpp", 'const char* kDir = "/root/data";'),
              ("a.cpp", f"#define TONUS_{WORKPLACE.upper()}_DATA_DIR 1"),
              ("docs/a.md", "logs in /home/tonus/x")]
    accept = [("deploy/scripts/x", 'tree="$(cd "$here/../.." && pwd)"'),
              ("deploy/systemd/u", "ExecStart=/usr/bin/tonus-%i --config /etc/tonus/x.yaml"),
              ("a.cpp", 'std::string(TONUS_SOURCE_DIR) + "/deploy/qos/x.xml"'),
              ("a.cpp", 'fs::path("/etc/tonus")'), ("x.sh", "cmd >/dev/null 2>&1"),
              ("docs/a.md", "see [the spec](spec.md) and ../README.md"),
              ("deploy/qos/p.xml", "<kind>RELIABLE</kind>"), ("a.md", "speed 1.5 m/s, (p - p0)/2"),
              ("a.md", "https://example.org/work/x"), ("b.yaml", "topic: /tonus/arm/stiffness"),
              ("a.md", "installed in `<prefix>/share/tonus`"), ("a.gp", 'plot dir."/x/y.csv"'),
              ("a.md", "10 /m along a singular direction"), ("x.sh", 'ls "$work"/out/x.deb'),
              ("a.md", "`ros2 topic echo /cell2/tonus/arm/stiffness`")]
    bad = [l for l in refuse if not problems_in_line(*l)]
    bad += [l for l in accept if problems_in_line(*l)]
    for rel, line in bad:
        print("self-test: rule wrong on %s: %s -> %s" % (rel, line, problems_in_line(rel, line)))
    return not bad


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    if not self_test():
        return 1
    failures = check(sys.argv[1])
    for f in failures:
        print(f)
    print("%d reference(s) outside the repository" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

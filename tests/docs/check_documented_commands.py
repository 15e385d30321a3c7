#!/usr/bin/env python3
"""Every command shown in README.md and docs/*.md runs as written (issue 13 section 4).

Usage: check_documented_commands.py SOURCE_DIR BUILD_DIR [--list]

Which text is a command (the rule):
  * a line of a fenced code block (``` or ```sh/bash/console; not yaml, text diagrams or IDL) or
    of a 4-space indented block, with a leading "$ " removed, or an inline code span `...`,
  * that starts with one of COMMAND_PREFIXES (build/bin/, build/tests/, tonus, tonus-<name>,
    bash tools/, deploy/scripts/, gnuplot)
  * and, for an inline span, has at least two arguments after the program (and after the `tonus`
    subcommand), or one when the program is given by path (build/bin/..., bash tools/...,
    deploy/scripts/...) or is gnuplot: `tonus estimate` or `tonus-replay --max-speed` in prose
    name a command or an option, they do not show a command line. A trailing "# comment" and a trailing "&" are removed; lines ending in "\\" are
    joined with the next line of the block, and so is an indented line that follows a command in
    a fenced block (a synopsis continued on the next line).

What is done with each command:
  * A SYNOPSIS (it contains a placeholder: "[", "<", "...", "|", or an upper-case word such as DIR,
    FILE, N, CAL.yaml) cannot run as written. The binary's help is run instead (`tonus <cmd>
    --help` or `tonus-<name> --help`): it must exit 0 and mention every --option the synopsis
    shows, so a synopsis cannot name an option the program does not have.
  * An EXAMPLE (no placeholder) runs as written in a fresh temporary directory that holds copies
    of deploy/, docs/, replay/ and services/ (so examples that write into them change nothing
    in the checkout), `build` -> the build tree, and build/bin first on PATH. It must exit 0.
    `tonus <command> --help` / `tonus-<name> --help` are run for every command the tool's help
    lists / every tonus-* binary in build/bin.
  * An example whose placeholder folder (DIR) is the output of another documented command runs
    after that command (PREREQUISITES), with DIR a real folder; an example that is documented to
    run inside that folder runs there. A gnuplot example must write (or rewrite) a file (it sets a
    terminal and an output), not only exit 0.
  * After all examples, the copies of deploy/, docs/, replay/ and services/ must be unchanged:
    an example that regenerates a shipped file (the calibration, the damping table, the LOPO
    report) must reproduce it byte for byte.
  * A command that starts with one of the SKIPPED prefixes is neither run nor checked; each has
    its reason (needs a running pipeline or DDS peers, takes minutes, or installs packages).
    These are covered by the integration tests named in the reason.
  A command that matches no rule fails the test: a new kind of documented command must be
  classified here.
"""
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

COMMAND_PREFIXES = re.compile(
    r"^(build/bin/\S|build/tests/\S|tonus(-[a-z-]+)?\s|bash tools/|deploy/scripts/|gnuplot\s)")

# prefix -> why it is not run here (and what covers it instead).
SKIPPED = {
    "bash tools/demo.sh": "installs packages as root and runs the whole pipeline (minutes)",
    "bash tools/test.sh": "builds and runs the whole suite (this test is part of it)",
    "deploy/scripts/tonus-pipeline": "starts/stops every service (integration_* tests)",
    "tonus-pipeline": "starts/stops every service (integration_* tests)",
    "build/bin/tonus-bench": "benchmarks take tens of seconds on a loaded host",
    "tonus-bench": "benchmarks take tens of seconds on a loaded host",
    "build/tests/dds_with_domain": "multi-process DDS run (the dds_* and closed-loop tests)",
    "build/tests/emg_recordings_test": "a test binary (run by ctest as EmgRecordings*)",
    "tonus-record": "needs DDS publishers on the domain (replay_* tests)",
    "tonus-replay --domain": "needs DDS subscribers on the domain (replay_* tests)",
    "tonus-replay --myo-upper replay": "needs DDS subscribers on the domain (replay_* tests)",
    "build/bin/tonus-monitor --domain": "needs a running pipeline (integration_* tests)",
    "gnuplot -e \"dir='out/closed_loop_dds'":
        "plots the output of the dds_with_domain closed-loop run above it (skipped)",
}

# command prefix -> (command that makes its DIR, folder to run it in relative to the temp dir).
PREREQUISITES = {
    "gnuplot -e \"set terminal pngcairo; set output 'DIR/force.png'":
        ("build/bin/tonus-robotsim-demo --output DIR", "."),
    "gnuplot plots.gp": ("tonus simulate --scenario thesis-4.2 --output DIR", "DIR"),
}

PLACEHOLDER = re.compile(r"[\[<|]|\.\.\.|\b[A-Z][A-Z0-9_]*(\.[a-z]+)?\b")


def code_candidates(path):
    """(line number, text) of every command-looking code line or span of a Markdown file."""
    lines = open(path, encoding="utf-8").read().split("\n")
    out = []
    in_fence = False
    fence_runs = False
    pending = None
    for number, line in enumerate(lines, 1):
        stripped = line.strip()
        if stripped.startswith("```"):
            in_fence = not in_fence
            language = stripped[3:].strip()
            fence_runs = language in ("", "sh", "bash", "console", "shell")
            continue
        block_line = None
        if in_fence and fence_runs:
            block_line = stripped
        elif not in_fence and line.startswith("    ") and stripped:
            block_line = stripped
        if block_line is not None:
            text = block_line[2:] if block_line.startswith("$ ") else block_line
            if pending is not None:
                pending = (pending[0], pending[1] + " " + text)
            elif in_fence and line[:1].isspace() and out and out[-1][2] == "fence" and \
                    out[-1][0] == number - 1:
                out[-1] = (number, out[-1][1] + " " + text, "fence")
                continue
            elif COMMAND_PREFIXES.match(text):
                pending = (number, text)
            if pending is not None:
                if pending[1].endswith("\\"):
                    pending = (pending[0], pending[1][:-1].rstrip())
                else:
                    out.append(pending + ("fence" if in_fence else "block",))
                    pending = None
            continue
        pending = None
        if in_fence:
            continue
        for span in re.finditer(r"`([^`\n]+)`", line):
            text = span.group(1).strip()
            if COMMAND_PREFIXES.match(text):
                out.append((number, text, "span"))
    return out


def clean(text):
    text = re.sub(r"\s+#\s.*$", "", text).strip()
    if text.endswith("&"):
        text = text[:-1].strip()
    return text


def shows_command_line(text):
    words = shlex.split(text)
    args = words[1:]
    if words[0] == "tonus" and args and not args[0].startswith("-"):
        args = args[2:] if args[0] == "bag" else args[1:]
    by_path = re.match(r"(build/|bash tools/|deploy/scripts/|gnuplot)", text)
    return len(args) >= (1 if by_path else 2)


def help_command(words):
    """The help invocation for a synopsis: `tonus <cmd> --help` or `<binary> --help`."""
    binary = words[0]
    if binary == "tonus" or binary.endswith("/tonus"):
        if "<command>" in words:
            return [binary, "<command>", "--help"]
        sub = [w for w in words[1:3] if re.fullmatch(r"[a-z][a-z-]*", w)]
        # `tonus bag info`, `tonus subject init`: two words; `tonus estimate`: one.
        if len(sub) == 2 and sub[0] not in ("bag", "subject"):
            sub = sub[:1]
        return [binary] + sub + ["--help"]
    return [binary, "--help"]


def all_files(root):
    for folder, _, names in os.walk(root, followlinks=False):
        if os.path.islink(folder):
            continue
        for name in names:
            yield os.path.relpath(os.path.join(folder, name), root)


def stamps(root):
    """Path -> modification time of every file under root (a rewritten file counts as written)."""
    return {rel: os.stat(os.path.join(root, rel)).st_mtime_ns for rel in all_files(root)}


def expand(invocation, build, work, env):
    """`tonus <command> --help` -> one per listed command; `tonus-<name>` -> one per binary."""
    if "<command>" in invocation:
        listing = subprocess.run([invocation[0], "--help"], cwd=work, env=env,
                                 capture_output=True, text=True, timeout=60).stdout
        names = re.findall(r"^\s{2,}([a-z][a-z-]+)\s{2,}\S", listing, re.M)
        return [[invocation[0], name, "--help"] for name in names] or [[invocation[0], "--help"]]
    if any("<name>" in w for w in invocation):
        binaries = sorted(f for f in os.listdir(os.path.join(build, "bin")) if f.startswith("tonus-"))
        return [[os.path.join("build/bin", b), "--help"] for b in binaries]
    return [invocation]


def main():
    source, build = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    list_only = "--list" in sys.argv[3:]
    docs = ["README.md"] + sorted(
        os.path.join("docs", f) for f in os.listdir(os.path.join(source, "docs")) if f.endswith(".md"))
    commands = []
    for doc in docs:
        for number, text, kind in code_candidates(os.path.join(source, doc)):
            text = clean(text)
            if kind == "span" and not shows_command_line(text):
                continue  # a name in prose, not a command
            commands.append((f"{doc}:{number}", text))
    # continuation lines moved a fenced command's number to its last line; that is fine for a
    # message (it points into the block).

    work = tempfile.mkdtemp(prefix="tonus-docs-")
    for folder in ("deploy", "docs", "replay", "services"):
        shutil.copytree(os.path.join(source, folder), os.path.join(work, folder), symlinks=True)
    shutil.copy(os.path.join(source, "README.md"), work)
    os.symlink(build, os.path.join(work, "build"))
    env = dict(os.environ)
    env["PATH"] = os.path.join(build, "bin") + os.pathsep + env.get("PATH", "")

    failures = []
    counts = {"run": 0, "synopsis": 0, "skipped": 0}
    for where, text in commands:
        skip = next((reason for prefix, reason in SKIPPED.items() if text.startswith(prefix)), None)
        if skip:
            counts["skipped"] += 1
            print(f"SKIP {where}: {text}\n     ({skip})")
            continue
        words = shlex.split(text)
        if PLACEHOLDER.search(text.replace("--help", "")) and not text.startswith("gnuplot"):
            counts["synopsis"] += 1
            invocation = help_command(words)
            print(f"SYNOPSIS {where}: {text}\n     checked against: {' '.join(invocation)}")
            if list_only:
                continue
            for one in expand(invocation, build, work, env):
                result = subprocess.run(one, cwd=work, env=env, capture_output=True, text=True,
                                        timeout=60)
                shown = result.stdout + result.stderr
                missing = [o for o in sorted(set(re.findall(r"--[a-z][a-z0-9-]*", text)))
                           if o != "--help" and o not in shown]
                if result.returncode != 0 or missing:
                    failures.append(f"{where}: `{text}`: `{' '.join(one)}` exit "
                                    f"{result.returncode}, options not in its help: {missing}")
            continue
        counts["run"] += 1
        print(f"RUN {where}: {text}")
        if list_only:
            continue
        cwd = work
        prerequisite = next((v for k, v in PREREQUISITES.items() if text.startswith(k)), None)
        if prerequisite:
            setup = subprocess.run(prerequisite[0], shell=True, cwd=work, env=env,
                                   capture_output=True, text=True, timeout=240)
            if setup.returncode != 0:
                failures.append(f"{where}: prerequisite `{prerequisite[0]}` exit {setup.returncode}")
                continue
            cwd = os.path.join(work, prerequisite[1])
        before = stamps(work)
        result = subprocess.run(text, shell=True, cwd=cwd, env=env, capture_output=True,
                                text=True, timeout=240)
        if result.returncode == 0 and text.startswith("gnuplot") and stamps(work) == before:
            failures.append(f"{where}: `{text}` exit 0 but wrote no file (no terminal/output set?)")
        if result.returncode != 0:
            tail = (result.stdout + result.stderr).strip().splitlines()[-5:]
            failures.append(f"{where}: `{text}` exit {result.returncode}:\n    " + "\n    ".join(tail))
    if not list_only:
        for folder in ("deploy", "docs", "replay", "services"):
            for rel in sorted(set(all_files(os.path.join(source, folder))) |
                              set(all_files(os.path.join(work, folder)))):
                a, b = os.path.join(source, folder, rel), os.path.join(work, folder, rel)
                if not (os.path.isfile(a) and os.path.isfile(b)):
                    failures.append(f"{folder}/{rel}: created or removed by a documented example")
                elif open(a, "rb").read() != open(b, "rb").read():
                    failures.append(f"{folder}/{rel}: a documented example regenerates it "
                                    "differently from the shipped file")
    shutil.rmtree(work, ignore_errors=True)

    print(f"\n{counts['run']} run, {counts['synopsis']} synopses checked against help, "
          f"{counts['skipped']} skipped")
    if counts["run"] == 0 or counts["synopsis"] == 0:
        failures.append("found no runnable example or no synopsis: the extraction rule is broken")
    for failure in failures:
        print("FAIL " + failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

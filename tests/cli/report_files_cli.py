"""`dener eval --json FILE` writes its report all or nothing (issue 12: on a full disk it left an
empty `FILE.tmp` behind). A full disk is simulated with a file size limit (RLIMIT_FSIZE, with
SIGXFSZ ignored so that write() fails with EFBIG instead of killing the program).

usage: report_files_cli.py DENER POLICY WORK"""
import os
import resource
import shutil
import signal
import subprocess
import sys


def expect(cond, what):
    if not cond:
        sys.exit(f"FAIL: {what}")


def limit_file_size(limit):
    def apply():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


def main():
    dener, policy, root = sys.argv[1:4]
    # The policy is evaluated from a copy: eval draws its snapshot next to the policy file.
    shutil.rmtree(root, ignore_errors=True)
    work = os.path.join(root, "reports")
    os.makedirs(work)
    os.makedirs(os.path.join(root, "policy"))
    policy = shutil.copy(policy, os.path.join(root, "policy"))
    out = os.path.join(work, "eval.json")
    args = [dener, "eval", policy, "--episodes", "2", "--seed", "3", "--json", out]

    # Too small a limit for the report: an error naming the file, no report, no temporary file.
    p = subprocess.run(args, capture_output=True, text=True, timeout=120, preexec_fn=limit_file_size(64))
    print(p.stderr)
    expect(p.returncode != 0, f"exit status {p.returncode} with a 64-byte file size limit")
    expect("eval.json" in p.stderr and "nothing was written" in p.stderr, f"message: {p.stderr!r}")
    expect(os.listdir(work) == [], f"files left behind: {os.listdir(work)}")

    # A report from before survives a failed rewrite unchanged.
    with open(out, "w") as f:
        f.write("{\"old\": true}\n")
    p = subprocess.run(args, capture_output=True, text=True, timeout=120, preexec_fn=limit_file_size(64))
    expect(p.returncode != 0, "second failing write succeeded")
    with open(out) as f:
        expect(f.read() == "{\"old\": true}\n", "the old report was changed")
    expect(sorted(os.listdir(work)) == ["eval.json"], f"files left behind: {os.listdir(work)}")

    # Without the limit the same command writes the report.
    p = subprocess.run(args, capture_output=True, text=True, timeout=120)
    expect(p.returncode == 0, f"exit status {p.returncode}: {p.stderr}")
    with open(out) as f:
        text = f.read()
    expect(text.lstrip().startswith("{") and "\"old\"" not in text, "report not rewritten")
    expect(sorted(os.listdir(work)) == ["eval.json"], f"files left behind: {os.listdir(work)}")
    print("ok")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""`dener keystore` against the openssl command line (an independent reader of the files).

usage: keystore_cli.py DENER WORKDIR

init and create-enclave must write SROS2's layout (ros2 security create_keystore /
create_enclave): the CA, its links, the domain's governance and each enclave's identity and
permissions, with private keys readable by the owner only. openssl must verify every signed
document against the CA and find the document's text inside unchanged, verify each identity
certificate against the identity CA, find the certificate's public key in key.pem, and read
the subject CN=<enclave>. The grants must be the role's (a proxy may publish poses and not
setpoints), and usage errors must exit 2 naming the problem.
"""
import os
import re
import shutil
import stat
import subprocess
import sys


def fail(msg):
    sys.exit(f"FAIL: {msg}")


def expect(cond, msg):
    if not cond:
        fail(msg)


def run(cmd, rc=0, regex=None):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    out = p.stdout + p.stderr
    print(f"$ {' '.join(cmd)} -> {p.returncode}")
    expect(p.returncode == rc, f"exit {p.returncode}, expected {rc}: {out}")
    if regex:
        expect(re.search(regex, out, re.S), f"output does not match {regex!r}: {out}")
    return p.stdout


def openssl(*args):
    return run(["openssl"] + list(args))


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    dener, work = sys.argv[1:]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    ks = os.path.join(work, "ks")
    run([dener, "keystore", "init", ks, "--domain", "7"])
    run([dener, "keystore", "create-enclave", ks, "/dener/ground", "--role", "ground", "--domain", "7"])
    run([dener, "keystore", "create-enclave", ks, "/lab/proxy_1", "--role", "proxy", "--domain", "7"])

    ca = os.path.join(ks, "public/ca.cert.pem")
    for rel, target in (("public/identity_ca.cert.pem", "ca.cert.pem"), ("public/permissions_ca.cert.pem", "ca.cert.pem"),
                        ("private/identity_ca.key.pem", "ca.key.pem"),
                        ("private/permissions_ca.key.pem", "ca.key.pem"),
                        ("enclaves/dener/ground/governance.p7s", "../../governance.p7s"),
                        ("enclaves/dener/ground/identity_ca.cert.pem", "../../../public/identity_ca.cert.pem")):
        path = os.path.join(ks, rel)
        expect(os.path.islink(path) and os.readlink(path) == target,
               f"{rel} should be a relative link to {target}, is {os.readlink(path) if os.path.islink(path) else 'a file'}")
    for rel in ("private/ca.key.pem", "enclaves/dener/ground/key.pem", "enclaves/lab/proxy_1/key.pem"):
        mode = stat.S_IMODE(os.stat(os.path.join(ks, rel)).st_mode)
        expect(mode == 0o600, f"{rel} has mode {oct(mode)}, expected 0600")

    # The CA: self-signed, a CA, prime256v1.
    text = openssl("x509", "-in", ca, "-noout", "-text")
    expect("CA:TRUE" in text and "prime256v1" in text and "ecdsa-with-SHA256" in text, f"CA: {text}")
    openssl("verify", "-CAfile", ca, ca)

    # Signed documents: verified against the CA, their content the .xml next to them.
    def verify_signed(p7s, xml):
        out = os.path.join(work, "content.txt")
        openssl("smime", "-verify", "-text", "-in", p7s, "-CAfile", ca, "-out", out)  # -text: the text/plain part
        content = open(out, "rb").read().replace(b"\r\n", b"\n")
        expect(content == open(xml, "rb").read(), f"{p7s} does not carry {xml} unchanged")
        return content.decode()

    gov = verify_signed(os.path.join(ks, "enclaves/governance.p7s"), os.path.join(ks, "enclaves/governance.xml"))
    expect("<id>7</id>" in gov and "<allow_unauthenticated_participants>false" in gov and
           "<data_protection_kind>ENCRYPT" in gov, f"governance: {gov}")

    for enclave, role_pub, role_not in (("dener/ground", "rt/*/cmd_position", "rt/*/pose"),
                                        ("lab/proxy_1", "rt/*/pose", "rt/*/cmd_position")):
        d = os.path.join(ks, "enclaves", enclave)
        cert, key = os.path.join(d, "cert.pem"), os.path.join(d, "key.pem")
        openssl("verify", "-CAfile", os.path.join(d, "identity_ca.cert.pem"), cert)
        subject = openssl("x509", "-in", cert, "-noout", "-subject", "-nameopt", "RFC2253")
        expect(subject.strip() == f"subject=CN=/{enclave}", f"{enclave}: {subject}")
        expect(openssl("x509", "-in", cert, "-noout", "-pubkey") == openssl("pkey", "-in", key, "-pubout"),
               f"{enclave}: key.pem is not the certificate's key")
        perms = verify_signed(os.path.join(d, "permissions.p7s"), os.path.join(d, "permissions.xml"))
        expect(f"<subject_name>CN=/{enclave}</subject_name>" in perms and "<id>7</id>" in perms, perms)
        publish = perms.split("<publish>")[1].split("</publish>")[0]
        expect(role_pub in publish and role_not not in publish, f"{enclave}: publish grant {publish}")
        # --poses mocap's default topic: the proxy writes it, the ground station reads it.
        subscribe = perms.split("<subscribe>")[1].split("</subscribe>")[0]
        mocap_in = subscribe if enclave == "dener/ground" else publish
        expect("<topic>rt/poses</topic>" in mocap_in, f"{enclave}: rt/poses missing from {mocap_in}")
        # --clock ros's /clock: the proxy (the simulator) writes it, the ground station reads it.
        expect("<topic>rt/clock</topic>" in mocap_in, f"{enclave}: rt/clock missing from {mocap_in}")
        clock_not = publish if enclave == "dener/ground" else subscribe
        expect("<topic>rt/clock</topic>" not in clock_not, f"{enclave}: rt/clock granted the other way: {clock_not}")
        # Both publish their ROS 2 graph entry (ros_discovery_info, --mode ros2's --ros-node).
        expect("<topic>ros_discovery_info</topic>" in publish, f"{enclave}: ros_discovery_info missing from {publish}")
        # --use-services: the ground station (client) sends requests and reads replies, the proxy
        # (server) the other way round, never both.
        rq_in, rr_in = (publish, subscribe) if enclave == "dener/ground" else (subscribe, publish)
        expect("<topic>rq/all/*Request</topic>" in rq_in and "<topic>rr/all/*Reply</topic>" in rr_in,
               f"{enclave}: service topics: publish {publish}, subscribe {subscribe}")
        expect("<topic>rq/all/*Request</topic>" not in rr_in and "<topic>rr/all/*Reply</topic>" not in rq_in,
               f"{enclave}: a service topic granted the other way: publish {publish}, subscribe {subscribe}")
        expect("<default>DENY</default>" in perms, perms)

    # Again with another role: the identity stays, the grant changes.
    before = open(os.path.join(ks, "enclaves/lab/proxy_1/cert.pem")).read()
    run([dener, "keystore", "create-enclave", ks, "/lab/proxy_1", "--role", "observer", "--domain", "7"])
    expect(open(os.path.join(ks, "enclaves/lab/proxy_1/cert.pem")).read() == before, "the identity was remade")
    expect("<publish>" not in open(os.path.join(ks, "enclaves/lab/proxy_1/permissions.xml")).read(),
           "an observer may publish")

    # Usage errors.
    run([dener, "keystore", "init", ks], 2, "already a keystore")
    run([dener, "keystore", "create-enclave", work, "/a", "--role", "ground"], 2, "is not a keystore")
    for bad, why in (("dener", "must start with '/'"), ("/dener/", "must not end"), ("/a//b", "empty segment"),
                     ("/a-b", "letters, digits"), ("/1a", "must not start with a digit")):
        run([dener, "keystore", "create-enclave", ks, bad, "--role", "ground"], 2, why)
    run([dener, "keystore", "create-enclave", ks, "/x", "--role", "admin"], 2, "--role")
    env_bad = dict(os.environ, ROS_DOMAIN_ID="1</id>")
    p = subprocess.run([dener, "keystore", "create-enclave", ks, "/x", "--role", "ground"], capture_output=True,
                       text=True, timeout=60, env=env_bad)
    expect(p.returncode == 2 and "ROS_DOMAIN_ID" in p.stderr, f"a bad ROS_DOMAIN_ID: {p.returncode} {p.stderr}")
    print("PASS")


if __name__ == "__main__":
    main()

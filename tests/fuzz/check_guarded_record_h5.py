"""Every fuzz_record_h5 finding that fails inside Debian's libhdf5 (crashes,
leaks, a huge allocation, a hang: findings/README.md, section 8), given to
one `pfwheel identify --json`: the command survives them all (each HDF5
record is read in a child process, src/io/child_call.hpp), reports each as
an error entry naming its file, and exits 2.
usage: check_guarded_record_h5.py PFWHEEL FINDINGS_DIR"""
import json
import os
import re
import subprocess
import sys

pfwheel, findings = sys.argv[1:3]
inputs = sorted(os.path.join(findings, f) for f in os.listdir(findings)
                if re.fullmatch(r"(crash|leak|oom|timeout)-[0-9a-f]+", f))
assert len(inputs) >= 10, inputs  # the kept findings are there
# A record spec names an HDF5 file by its .h5 extension (FILE.h5:/GROUP),
# so each input gets a FILE.h5 link.
specs = []
tmp = os.environ.get("TMPDIR", "/tmp") + f"/pfw_guarded_{os.getpid()}"
os.makedirs(tmp, exist_ok=True)
for f in inputs:
    link = os.path.join(tmp, os.path.basename(f) + ".h5")
    if not os.path.lexists(link):
        os.symlink(os.path.abspath(f), link)
    specs.append(link + ":/record")
# 5 s per record: the hang among them is stopped there (about 0.1 s each
# for the others).
r = subprocess.run([pfwheel, "identify", "--json", "--record-timeout-s", "5", *specs],
                   capture_output=True, text=True, timeout=600)
for link in specs:
    os.unlink(link.rsplit(":", 1)[0])
os.rmdir(tmp)
assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
doc = json.loads(r.stdout)
assert len(doc["records"]) == len(specs)
for spec, entry in zip(specs, doc["records"]):
    assert entry["file"] == spec and "error" in entry, entry
    # The message names the file and the group, whatever the reason.
    assert entry["error"].startswith(spec.rsplit(":", 1)[0] + ": /record"), entry
kinds = {}
for entry in doc["records"]:
    m = re.search(r"the reader process (was killed by signal \d+|did not finish|ended with status \d+)", entry["error"])
    key = m.group(1) if m else "refused by pfwheel's checks"
    kinds[key] = kinds.get(key, 0) + 1
print("ok:", len(specs), "records, each an error entry:", kinds)

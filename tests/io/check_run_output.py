#!/usr/bin/env python3
"""Cross-checks a finished pfwheel run folder: run.xdmf is well-formed XML of
the expected XDMF 3 shape, and every HDF5 reference in it names a dataset of
run.h5 with the dimensions the XDMF declares. Usage: check_run_output.py DIR"""
import json
import os
import sys
import xml.etree.ElementTree as ET

import h5py

d = sys.argv[1]
root = ET.parse(os.path.join(d, "run.xdmf")).getroot()  # raises on malformed XML
assert root.tag == "Xdmf" and root.get("Version") == "3.0", root.attrib
coll = root.find("Domain/Grid")
assert coll.get("GridType") == "Collection" and coll.get("CollectionType") == "Temporal"
grids = coll.findall("Grid")
with h5py.File(os.path.join(d, "run.h5"), "r") as f:
    assert len(grids) == len(f["snapshots"]), (len(grids), list(f["snapshots"]))
    times = []
    for g in grids:
        times.append(float(g.find("Time").get("Value")))
        topo = g.find("Topology")
        assert topo.get("TopologyType") == "Polyvertex"
        n = int(topo.get("NumberOfElements"))
        items = g.findall(".//DataItem")
        assert len(items) == 6, len(items)  # connectivity, geometry, 4 attributes
        for it in items:
            fname, path = it.text.strip().split(":", 1)
            assert fname == "run.h5", fname
            ds = f[path]
            dims = tuple(int(x) for x in it.get("Dimensions").split())
            assert ds.shape == dims, (path, ds.shape, dims)
            assert dims[0] == n
        snap = g.find("Geometry/DataItem").text.strip().split(":", 1)[1].rsplit("/", 1)[0]
        assert abs(f[snap].attrs["time_s"] - times[-1]) <= 1e-15 * max(1.0, abs(times[-1]))
    assert times == sorted(times), times
    assert f.attrs["status"] in ("completed", "interrupted")
    assert isinstance(f.attrs["config_text"], str)
json.load(open(os.path.join(d, "summary.json")))
print("ok:", len(grids), "snapshots")

"""Reader of the per-vertex dumps the authors' released code writes (docs/csf-method.md,
"Variant authors-code"): the reference our ``authors-code`` variant is checked against by
tests/test_field.py and benchmarks/bench_authors_code.py. The dumps are not part of the
repository (``../shared/data/authors-code/``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def read_sizing_dump(path):
    """Parse ``hand_sizing.txt``.

    Four header lines of ``key value`` pairs (``L_ave``, ``N``, ``min``, ``max``, ``hisMax``,
    ``c_base``, ``indexC_Base``) and one ``li t1 t2 t3 t4`` line of thresholds, then the bin
    counts on one line, then one target length per vertex.

    Returns
    -------
    header : dict
        The header values (float; ``"li"`` a list of the thresholds).
    bins : (bins,) int
    sizes : (n,) float
        Target length per vertex, in the input file's vertex order.
    """
    lines = Path(path).read_text().split("\n")
    header: dict = {}
    for line in lines[:4]:
        tok = line.split()
        if tok[0] == "li":
            header["li"] = [float(x) for x in tok[1:]]
        else:
            header.update({tok[i]: float(tok[i + 1]) for i in range(0, len(tok), 2)})
    bins = np.array([int(x) for x in lines[4].split()])
    sizes = np.array([float(x) for x in lines[5:] if x.strip()])
    return header, bins, sizes

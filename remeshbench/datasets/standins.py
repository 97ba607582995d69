"""Stand-ins for the paper's data sets, built from real meshes that install offline here.

The paper's Tables 1-2 use 10 SHREC models and Tables 3-4 eight ModelNet classes; neither is
redistributable here. ``shrec-standin`` and ``modelnet-standin`` pick, from the Debian CGAL demo
data (``remeshbench datasets install cgal``) and pymeshlab's / pymeshfix's samples, meshes that
cover the same properties; each member's card says which property and which paper model or class
it stands in for. They are stand-ins, not substitutes: reports say so in every table
(``Suite.note``), and numbers on them are not comparable one-to-one with the paper's.
"""

from __future__ import annotations

__all__ = ["SHREC_STANDINS", "MODELNET_STANDINS"]

# id -> card. Topology and vertex counts measured after preparation (docs/datasets.md,
# "shrec-standin" / "modelnet-standin": every member's input size and why it was picked). The paper
# asks every method for 10,000 vertices; a member of at least that size is preferred for each card
# (so the methods coarsen, as on the paper's SHREC models), and a card that only a coarser mesh
# fits says so.
SHREC_STANDINS = {
    "cgal/refined_elephant": "elephant, closed, genus 3, 44k vertices: stands in for the paper's "
    "'elephant' (the same animal, not the SHREC file), and for SHREC's organic shapes of genus > 0",
    "cgal/diplodocus": "dinosaur, genus 0, 24k vertices, two small holes: stands in for "
    "'tyrannosaurus' (a sculpted reptile with a long tail, neck and legs, i.e. thin protrusions)",
    "cgal/man": "human figure, closed, genus 0, 17k vertices: stands in for 'centaur' (a sculpted "
    "body with limbs and a head)",
    "cgal/camel": "quadruped, closed, genus 0, 9.8k vertices: stands in for 'crocodile' / 'ant' "
    "(long thin legs, a smooth body); 2 % below the 10k target, the only thin-legged animal "
    "installed (the 10k+ bears have stubby legs)",
    "cgal/hand": "hand, closed, genus 0, 1.2k vertices: stands in for the paper's 'hand' (fingers: "
    "high curvature tips next to flat palms), at a much coarser input resolution (no other hand is "
    "installed; the paper's own 20k hand.obj resolves paper-shrec when it is in the SHREC folder), "
    "so every method refines it 8x",
    "cgal/armadillo": "Stanford armadillo, closed scan reconstruction, genus 0, 26k vertices: "
    "stands in for the detailed, bumpy SHREC models ('spider', 'bird'); a scan, not a sculpt",
    "pymeshfix/stanford-bunny": "raw Stanford bunny scan, open (holes kept), non-manifold until "
    "prepared, 50k vertices: a dirty real scan, which SHREC's curated models are not, but users' "
    "scans are",
    "cgal/ChineseDragon-10kv": "Chinese dragon scan, open (2 boundary loops), 10k vertices: fine "
    "scales and thin whiskers, stands in for the thin-feature models ('crane', 'light')",
    "cgal/mannequin-devil": "sculpted devil head, open (1 boundary loop), 13k vertices: an open "
    "sculpted surface (boundaries must be kept)",
    "cgal/femur": "femur, closed, genus 2, 3.9k vertices: an organic shape of genus > 1; coarser "
    "than the 10k target (the only installed organic mesh of genus > 1 with 10k+ vertices is the "
    "elephant above)",
}

# ModelNet's own files are low-poly CAD models (the paper remeshes them up to 10k), so most of
# these coarser members are at ModelNet's scale; fandisk is taken at its 15.8k resolution.
MODELNET_STANDINS = {
    "pymeshlab/airplane": "airplane, closed, 5.4k vertices: stands in for ModelNet 'airplane' "
    "(thin wings and tail, flat panels meeting at creases); coarser than 10k, as ModelNet files are",
    "cgal/boeing": "airliner CAD model, closed, genus 10, 1.3k vertices, inconsistently oriented "
    "until prepared: a second 'airplane', dirty and low-poly as ModelNet files often are",
    "cgal/fandisk_large": "fandisk CAD part, closed, 15.8k vertices: sharp creases and corners, "
    "flat and cylindrical patches (the 'bathtub' / 'sofa' kind of man-made geometry); the 15.8k "
    "version of the 6.5k fandisk",
    "cgal/turbine": "turbine CAD part, closed, genus 11, 9.2k vertices: high genus (holes through "
    "the part), thin blades; coarser than 10k (no finer high-genus CAD part is installed)",
    "cgal/cheese": "cheese block, closed, genus 133, 8.6k vertices: very high genus with sharp "
    "rims, the extreme of man-made topology; coarser than 10k",
    "cgal/mech-holes-shark": "mechanical part with 4 open holes, 5.2k vertices: CAD with boundaries "
    "(the 'bowl' / 'bottle' kind of open man-made surface); coarser than 10k",
    "cgal/blade": "blade, open (2 boundary loops), 8.2k vertices: a thin part with long, thin "
    "triangles (ModelNet's slivers); coarser than 10k",
    "cgal/ALSTOM_TEST4": "CAD assembly of 6 open pieces, 1.1k vertices: several components, as in "
    "ModelNet 'car' / 'bed' models; low-poly, as ModelNet files are",
}

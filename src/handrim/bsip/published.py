"""Published result the stage compares against (comparison only, never a default).

Thesis Table 3.2: the 2D upper-arm and forearm parameters identified by the thesis (GPOPS-II
direct collocation). The bsip stage shows them beside its own identification and the 3D BSIPs
(report page and the ``thesis_table_3_2`` row of ``fit_quality.csv``). Downstream stages read
``bsip_2d.csv``, never this module.
"""

from __future__ import annotations

from handrim.models import Segment2D

THESIS = "Brown (2018), MASc thesis, University of Waterloo"

#: Table 3.2: length (m), COM from the proximal joint (m), mass (kg), inertia about the COM (kg·m²)
TABLE_3_2: dict[str, Segment2D] = {
    "upper_arm": Segment2D(length_m=0.291, com_m=0.141, mass_kg=2.65, inertia_kgm2=0.00253),
    "forearm": Segment2D(length_m=0.244, com_m=0.133, mass_kg=1.26, inertia_kgm2=0.00301),
}

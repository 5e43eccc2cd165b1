"""Stage ``torque``: Biodex exports → maximal data sets → fitted torque generators (SPEC §2).

* :mod:`handrim.torque.functions` — every formula once, for numpy and CasADi.
* :mod:`handrim.torque.params` — the ``params.json`` contract (writer and typed loader).
* :mod:`handrim.torque.maximal` — Yeadon/King maximal data sets from the exports.
* :mod:`handrim.torque.fit` — weighted torque–velocity, torque–angle and passive fits.
* :mod:`handrim.torque.stage` — ``handrim fit-torque`` (the CLI and the Snakemake rule).
"""

"""Figures and the reproduction report (issue 5).

- the data: HDF5 result files -> plain numpy dicts (``results.plot_data``)
- ``figures``: pure functions dict -> matplotlib Figure (Agg canvas, no pyplot)
- ``render``: write figures to files (PNG/SVG/PDF), refusing to replace without overwrite
- ``report``: run the paper's sweeps, check the paper's claims, write report.md
"""

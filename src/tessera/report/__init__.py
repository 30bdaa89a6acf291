"""`tessera report`: the thesis' benchmark figures redrawn from any number of result files.

data.py    result files -> series (one per file, labelled by device)
charts.py  matplotlib (Agg, no display) figures, each with the table of its numbers
html.py    one self-contained HTML page: images embedded as base64 PNG, tables under each chart
"""

"""``getup bench``: the paper's Table II as data, the cells, the results and the tables."""

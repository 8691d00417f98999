# report: tables and plots from evaluate's results (report.md, report.html, results.json, PNGs).
title: plan2evolve report  # the first heading of report.md and the HTML page's title
digits: 2                  # decimals of rates and scores in the tables (results.json keeps full precision)
published: true            # add the paper's Table 1 rows (published figures, not measured here) to the Table 1-shaped table and results.json
plots: true                # write success_by_bin.png, success_vs_tokens.png, success_by_family.png and show them
html: true                 # write report.html: the same content with the images inlined
dpi: 120                   # resolution of the PNGs
value_labels_max: 4        # print each bar's rate on it when at most this many models are compared

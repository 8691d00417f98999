# report: tables and plots from evaluate's results (report.md, report.html, results.json, PNGs).
title: plan2evolve report  # the first heading of report.md and the HTML page's title
digits: 2                  # decimals of rates and scores in the tables (results.json keeps full precision)
published: true            # add the paper's published rows (Tables 1-4, not measured here) beside the measured ones, and to results.json
plots: true                # write success_by_bin.png, success_vs_tokens.png, success_by_family.png (and cot_quality.png with compare_runs) and show them
html: true                 # write report.html: the same content with the images inlined
dpi: 120                   # resolution of the PNGs
value_labels_max: 4        # print each bar's rate on it when at most this many models are compared
# How the "overall" columns aggregate the families. pooled: every problem counts once (the paper's reading: its
# Overall is the problem-weighted mean of its family columns); family_mean: every family counts once.
overall: pooled
# Families left out of the overall columns. The paper's Overall leaves out BW Classic (it equals the mean over the
# 1,400 problems of its seven 200-problem test sets): experiment=paper sets [bw_classic]. []: every family.
overall_exclude: []
# Other runs to compare with this one (names of runs under the same outputs folder, or run folders): their
# evaluate summary, make_cot's CoT checks and aligner model give the CoT-quality table and figure (the paper's
# Figure 3) and the CoTs-kept-vs-filtered comparison (paper vs paper_verified). []: this run only.
compare_runs: []
grid_episodes: 3           # grid navigation episodes drawn as PNGs (the full board, each row's trajectory): the first
                           # evaluated problems; 0: none
scene_episodes: 4          # scene-graph search episodes drawn as PNGs (each row's final map, the rooms it found by
                           # label, the true rooms, frontiers, path, target): the scenarios in turn; 0: none

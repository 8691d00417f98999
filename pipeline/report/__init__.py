"""The report stage's library: tables, plots and pages built from evaluate's summary.

One module a job: ``inputs`` reads the run's outputs, ``published`` holds the
paper's figures, ``document`` is the neutral block model (headings, text,
tables, images) with its Markdown writer, ``tables`` and ``plots`` build the
blocks and pictures, ``html`` writes the self-contained page, ``build``
assembles the report in order and ``results`` writes ``results.json``.
A task kind brings its own section (``TaskKind.report_section``, in
``pipeline/kinds/<kind>/``); ``episodes`` holds what the kinds' episode
sections share.
"""

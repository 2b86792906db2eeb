"""The user study of the paper's Section IV: protocol, schedule, database, session, questionnaire, analysis, export.

Modules:
    protocol: the study protocol as a YAML file, read and checked with the line of every problem.
    schedule: each participant's order of rounds (seeded random, or a balanced Latin square).
    database: the study's SQLite file: schema, transactions, the append-only log.
    lock: one session per participant at a time.
    questionnaire: the questionnaire's interface, and the terminal one.
    web: the questionnaire as a local web page, with the experimenter's progress page.
    runner: one participant's session: practice, rounds, questionnaires, resume.
    simulate: a whole study of simulated participants.
    objective: a round's objective metrics from its run's summary.
    analysis: Table I, means and paired comparisons, and the hypotheses' verdicts.
    figure: the paper's Fig. 4.
    report: the Markdown report and ``analysis.json``.
    export: tidy ``rounds`` and ``answers`` tables as CSV or Parquet.

Import from the modules: the package itself imports none of them, so that a command that does not
analyze never pays for importing scipy.
"""

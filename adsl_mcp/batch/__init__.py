"""``adsl batch``: many prompts or programs at once, into one dataset.

Items (:mod:`.items`) are done by one per-item function (:mod:`.work`),
scheduled by an engine (:mod:`.engines`: a local process pool, or Ray),
with the batch's model calls bounded by one gate (:mod:`.limits`); the
dataset's index, summary and HTML report (:mod:`.report`) are derived from
the items' records (:mod:`.run`).
"""

# @package _global_
# python scripts/report.py source=FOLDER_OR_ARCHIVE [out=DIR] [archive=true]
source: ???        # a multirun folder (runs holding results.jsonl), or a table's records.jsonl.gz
out: null          # where to write; null: the folder itself, or the archive's folder
archive: false     # also write records.jsonl.gz: every run's config, piles and attempts (from a folder)
reference: null    # a table's records.jsonl.gz: also write agreement.md, each row against the reference's intervals

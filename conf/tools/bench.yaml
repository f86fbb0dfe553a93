# @package _global_
# python scripts/bench.py [parts=[pick,planning]] [repeats=3] [json=true]
parts: []          # of world, arm, perception, planning, pick; [] runs every part
repeats: 5         # runs per figure; the median is reported
json: false        # print one JSON object with every figure instead of the table

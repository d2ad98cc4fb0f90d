"""Scenario texts the scenario tests edit (``BASE.replace(...)``): ``HEADER`` an empty 5 m square
with start and goal, ``BASE`` the same with one box between them."""

HEADER = """name = "t"
length_unit = "m"
start = [1.0, 1.0]
goal = [4.0, 4.0]
[workspace]
x = [0.0, 5.0]
y = [0.0, 5.0]
[limits]
v_max = 0.5
a_max = 0.5
j_max = 0.5
[timing]
segment_duration = [0.5, 10.0]
"""

BASE = HEADER + """[[obstacles]]
name = "box"
kind = "rectangle"
center = [2.5, 2.5]
size = [1.0, 1.0]
"""

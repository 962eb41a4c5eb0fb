"""Derived dimensions and placements, computed once from validated parameters.

Pure numpy, no solids: the validation rules, the part builders and the assembly all read
the same numbers from here, so a rule can never check something other than what is built.
"""

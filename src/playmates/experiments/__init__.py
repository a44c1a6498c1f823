"""The paper's simulation study (Sections 3-5 and 7 of Cakmak et al.) from the command line.

``core`` defines conditions and plays them fast (all repetitions at once), ``reference`` plays
them one episode at a time through the per-interaction API, ``suite`` lists the conditions of
every figure and table and turns results into records, ``stats`` holds the ANOVA and t-tests,
``plots`` draws the figures, ``claims`` checks the paper's claims, ``cli`` is
``playmates experiment``.
"""

"""Scenes with ground truth for measuring the vision stage: benchmark and test tools, not a robot.

``scenegen`` draws family A (menu boards, fridge interiors, store shelves), the family the reader
was developed against; ``storefront`` draws family B (vending machines, shelf tags, chalkboards,
glass fridge doors), written apart from it with no shared layout code, to measure the reader on
scenes it was not tuned for; ``score`` holds the truth and the one scorer both are judged by.
The simulated robot's own pictures are ``errandbot.robot.scenes``. Rejected: keeping the
generators in ``robot/``, which made a benchmark tool look like a robot backend.
"""

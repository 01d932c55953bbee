"""A process of tests/test_durable.py: one errand-shaped DBOS workflow on ``errandbot.durable``.

``python durable_child.py MODE DB EXECUTOR LOG RUN_ID [DEAD]``: ``run`` starts the workflow and
prints ``asked`` once its question is published, then waits to be killed; ``serve`` only
launches (DBOS recovers this executor's pending workflows) and prints the run's result;
``recover`` launches, prints the workflow's DBOS status, takes over executor ``DEAD``'s workflows
and prints the result. Each robot action appends its idempotency key to ``LOG`` (and a
``begin`` line first when ``DURABLE_SLOW`` makes the purchase take that many seconds);
``DURABLE_WAIT`` is how long the question waits for its answer (seconds, default 3600).
"""

from __future__ import annotations

import json
import os
import sys
import time

from dbos import DBOS, SetWorkflowID

from errandbot.durable import QUESTION, Engine, answer_topic

MODE, DB, EXECUTOR, LOG, RUN_ID = sys.argv[1:6]
WAIT = float(os.environ.get("DURABLE_WAIT", "3600"))
SLOW = float(os.environ.get("DURABLE_SLOW", "0"))


@DBOS.step()
def act(run_id: str, index: int, skill: str, arg: str) -> str:
    """A robot action: its key goes to the log (the simulated robot's action log)."""
    if SLOW and skill == "buy":
        with open(LOG, "a", encoding="utf-8") as fh:
            fh.write(f"{run_id}:{index} begin\n")
        time.sleep(SLOW)
    with open(LOG, "a", encoding="utf-8") as fh:
        fh.write(f"{run_id}:{index} {skill} {arg}\n")
    return f"{skill} {arg} done"


@DBOS.workflow()
def errand(run_id: str) -> dict[str, object]:
    """Go, look, ask which food, wait for the answer, buy it."""
    act(run_id, 0, "go", "subway")
    act(run_id, 1, "look", "menu")
    DBOS.set_event(QUESTION, {"id": "q1", "variable": "food", "options": ["tuna", "egg"]})
    item = DBOS.recv(answer_topic("q1"), timeout_seconds=WAIT)
    if item is None:
        return {"item": None, "again": None}
    act(run_id, 2, "buy", str(item))
    again = DBOS.recv(answer_topic("q1"), timeout_seconds=0.5)
    return {"item": item, "again": again}


def main() -> None:
    engine = Engine(DB, EXECUTOR).start()
    print(json.dumps({"launch_s": engine.launch_s}), flush=True)
    if MODE == "run":
        with SetWorkflowID(RUN_ID):
            DBOS.start_workflow(errand, RUN_ID)
        DBOS.get_event(RUN_ID, QUESTION, timeout_seconds=60)
        print("asked", flush=True)
        time.sleep(600)
    if MODE == "recover":
        status = DBOS.get_workflow_status(RUN_ID)
        print(json.dumps({"before": status.status if status else None}), flush=True)
        print(json.dumps({"recovered": engine.recover([sys.argv[6]])}), flush=True)
    result: dict[str, object] = DBOS.retrieve_workflow(RUN_ID).get_result()
    print(json.dumps({"result": result}), flush=True)
    engine.stop()


if __name__ == "__main__":
    main()

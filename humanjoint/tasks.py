"""The recording tasks a trial can belong to (the folder of ``raw_dir`` it lives in; docs/data-formats.md).

``step``: visual step-tracking trials (thesis Section 2.2.1); ``disturbance``:
disturbance-rejection trials under a torque the robot applies (Section 2.2.2).
Each task is scored with the forward model of its paradigm
(:data:`humanjoint.fit.paradigms.PARADIGMS`).
"""

#: In this order: a synthetic trial's random stream is seeded with its task's index, so a new task goes last.
TASKS: tuple[str, ...] = ("step", "disturbance")

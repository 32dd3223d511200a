"""Time the audit of the shipped reference tables (goal: under 10 s). Prints JSON."""

import json
import time


def main() -> dict:
    t0 = time.perf_counter()
    from identify.audit import audit_tables
    t_import = time.perf_counter() - t0
    t1 = time.perf_counter()
    report = audit_tables()
    t_first = time.perf_counter() - t1
    t2 = time.perf_counter()
    audit_tables()
    t_repeat = time.perf_counter() - t2
    d = report.to_dict()
    return {
        "import_s": t_import,
        "audit_first_s": t_first,
        "audit_repeat_s": t_repeat,
        "checked": d["checked"],
        "findings": len(d["findings"]),
    }


if __name__ == "__main__":
    print(json.dumps(main(), indent=2))

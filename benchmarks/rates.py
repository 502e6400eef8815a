"""The rate table the design benchmarks print (evaluations per second, each against the
serial rate)."""


def print_rates(title: str, rates: dict[str, float], notes: list[str], serial: str,
                width: int) -> None:
    """Print ``title``, then each rate of ``rates`` with its ratio to ``rates[serial]``, then
    ``notes``."""
    print(f"\n\n{title}")
    base = rates.get(serial)
    for name, rate in rates.items():
        ratio = "" if not base or name == serial else \
            f"   x {rate / base:.2f} of the serial objective"
        print(f"  {name:{width}s} {rate:8.2f} evaluations/s{ratio}")
    for line in notes:
        print("  " + line)

"""A README block quoting a test's output: the lines of the ``` block after MARKER must be among
the printed lines, in order (whitespace runs compared as one space). Returns the failures."""


def norm(line):
    return " ".join(line.split())


def check_block(readme, marker, printed):
    printed = [norm(p) for p in printed]
    lines = open(readme, encoding="utf-8").read().splitlines()
    if marker not in lines:
        return [f"{readme}: no {marker} block"]
    i = lines.index(marker) + 1
    if i >= len(lines) or not lines[i].startswith("```"):
        return [f"{readme}:{i}: {marker} not followed by a ``` block"]
    pos, j = 0, i + 1
    while j < len(lines) and not lines[j].startswith("```"):
        q = norm(lines[j])
        if q:
            try:
                pos = printed.index(q, pos) + 1
            except ValueError:
                return [f"{readme}:{j + 1}: not printed (in this order): {lines[j]}"]
        j += 1
    return []

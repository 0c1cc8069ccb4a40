"""Two-block variants of the paper arm's 8-lane C IK body (scripts/two_blocks_c).

Reads an emitted header, takes the straight-line body of `paper_arm_ik_lanes8` (one
statement per line) and writes x2.c: the header in implementation mode and three
functions on two blocks of 8 targets (A and B), each `noinline`:
- x2_plain: the body called twice (what the batch does, one block after the other);
- x2_interleaved: every statement for A, then the same for B, statement by statement;
- x2_sequential: A's statements, then B's, in one function (constants shared).
Usage: python3 two_blocks_c.py HEADER OUT.c
"""
import re
import sys

header, out_path = sys.argv[1], sys.argv[2]
src = open(header).read()
start = src.index("void paper_arm_ik_lanes8(const PAPER_ARM8_v *target")
body_start = src.index("{\n", start) + 2
body_end = src.index("\n}\n", body_start)
lines = [
    line
    for line in src[body_start:body_end].split("\n")
    if line.strip() and line.strip() not in ("int l;", "(void)l;")
]
temp = re.compile(r"\b([tc]\d+)\b")


def renamed(line, block):
    line = temp.sub(lambda m: f"{block}_{m.group(1)}", line)
    for array in ("target", "joints", "status"):
        line = re.sub(rf"\b{array}\[", f"{array}{block}[", line)
    return line


def signature(name):
    return (
        f"__attribute__((noinline)) PAPER_ARM_TARGET_V4 void {name}("
        "const PAPER_ARM8_v *targetA, PAPER_ARM8_v *jointsA, PAPER_ARM8_m *statusA, "
        "const PAPER_ARM8_v *targetB, PAPER_ARM8_v *jointsB, PAPER_ARM8_m *statusB)"
    )


out = ["#define PAPER_ARM_IMPLEMENTATION", f'#include "{header}"']
out.append(signature("x2_interleaved") + " {")
for line in lines:
    out += [renamed(line, "A"), renamed(line, "B")]
out.append("}")
out.append(signature("x2_sequential") + " {")
out += [renamed(line, "A") for line in lines] + [renamed(line, "B") for line in lines]
out.append("}")
out.append(signature("x2_plain") + " {")
out.append("    paper_arm_ik_lanes8(targetA, jointsA, statusA);")
out.append("    paper_arm_ik_lanes8(targetB, jointsB, statusB);")
out.append("}")
open(out_path, "w").write("\n".join(out) + "\n")

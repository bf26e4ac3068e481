"""The step loop's own profile: the CPU's cycle counter read between its parts.

Each chunk adds the ticks spent in each part of the step (PART_NAMES) to Record.ticks, so
any run, at any settings and under any load, says where its time went (benchmarks/engine.py
prints it per particle-step). Reading the counter costs ~20 cycles, ~8 reads a step: under
0.1 ns per particle-step at 2000 grains. Ticks count at the counter's constant rate
(wall time on the core, not the process's CPU time): benchmarks/engine.py converts them
with a rate it measures.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core.extending import intrinsic

#: Parts of one step, in the loop's order (indices into Record.ticks).
PART_NAMES = ("walls", "rebuild", "forces", "contact stats", "forcing", "measurements",
              "kick-drift")
(PT_WALLS, PT_REBUILD, PT_FORCES, PT_CONTACT_STATS, PT_FORCING, PT_MEASUREMENTS,
 PT_KICK_DRIFT) = range(len(PART_NAMES))
N_PARTS = len(PART_NAMES)


@intrinsic
def read_ticks(typingctx):
    """The CPU's cycle counter (llvm.readcyclecounter: rdtsc on x86), an int64."""

    def codegen(context, builder, signature, args):
        fn = builder.module.declare_intrinsic("llvm.readcyclecounter", fnty=ir.FunctionType(
            ir.IntType(64), []))
        return builder.call(fn, [])

    return types.int64(), codegen

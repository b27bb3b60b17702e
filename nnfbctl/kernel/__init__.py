"""The kernel: what every layer may import (errors, types, paths, the pytree and linear-algebra
helpers, interrupts, noise, progress, the component protocols and the registry)."""

# Seeded procedural objects: household primitives and Dex-Net-style adversarial shapes.
_target_: mvp_tasks.objects.procedural.ProceduralObjectSet
library_size: 40           # objects per category; a pile draws from them
library_seed: 0            # fixes the library itself
# Challenging household materials (visual only; the D435 model loses them as the README's sensor
# section says): shares of the household library. The paper's household set "include[s] ...
# visually challenging objects which are transparent or black" without a count; 10 % each is about
# one black and one transparent object in a pile's 10 household objects. All 0: every object matte.
black_share: 0.1
transparent_share: 0.1
specular_share: 0.0

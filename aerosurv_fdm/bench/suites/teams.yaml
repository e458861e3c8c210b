# Team size and UFV speed, zero-shot: every policy as it is (no retraining) on the quick start's mission
# with 2 to 8 searchers and a UFV at 1.0, 1.5 (the default) and 2.0 times the searchers' 300 km/h.
description: 2 to 8 searchers x UFV speed 1.0 to 2.0 x the searchers', zero-shot
scenarios:
  - mission: quickstart
    name: n2-ufv1.0x
    set: [searchers.count=2, ufv.speed_kmh=300]
  - mission: quickstart
    name: n2-ufv1.5x
    set: [searchers.count=2, ufv.speed_kmh=450]
  - mission: quickstart
    name: n2-ufv2.0x
    set: [searchers.count=2, ufv.speed_kmh=600]
  - mission: quickstart
    name: n3-ufv1.0x
    set: [searchers.count=3, ufv.speed_kmh=300]
  - mission: quickstart
    name: n3-ufv1.5x
    set: [searchers.count=3, ufv.speed_kmh=450]
  - mission: quickstart
    name: n3-ufv2.0x
    set: [searchers.count=3, ufv.speed_kmh=600]
  - mission: quickstart
    name: n4-ufv1.0x
    set: [searchers.count=4, ufv.speed_kmh=300]
  - mission: quickstart
    name: n4-ufv1.5x
    set: [searchers.count=4, ufv.speed_kmh=450]
  - mission: quickstart
    name: n4-ufv2.0x
    set: [searchers.count=4, ufv.speed_kmh=600]
  - mission: quickstart
    name: n6-ufv1.0x
    set: [searchers.count=6, ufv.speed_kmh=300]
  - mission: quickstart
    name: n6-ufv1.5x
    set: [searchers.count=6, ufv.speed_kmh=450]
  - mission: quickstart
    name: n6-ufv2.0x
    set: [searchers.count=6, ufv.speed_kmh=600]
  - mission: quickstart
    name: n8-ufv1.0x
    set: [searchers.count=8, ufv.speed_kmh=300]
  - mission: quickstart
    name: n8-ufv1.5x
    set: [searchers.count=8, ufv.speed_kmh=450]
  - mission: quickstart
    name: n8-ufv2.0x
    set: [searchers.count=8, ufv.speed_kmh=600]

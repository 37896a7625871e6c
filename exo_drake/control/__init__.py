"""The controller blocks: the amplification filter K(s) (eqs. 15-17), the
vibration watchdog (Sec. VII-B), the inter-foot force task (Sec. IV) and the
Shared-Body Controller LP (Sec. V, eqs. 39-43) with its own model, fallbacks,
reference lexicographic solver and safety monitor."""

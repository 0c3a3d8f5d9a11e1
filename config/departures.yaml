# The default profile's departures from the paper's literal protocol, and the claims each one
# could flip: the last column of the README's trust table (workflow/scripts/trust_table.py).
# One entry per row of docs/protocol.md, section 5 (the departures table, with each measured
# effect and its source). `claims` lists the claim ids (or `all`); `why` says what of the
# departure's measured effect those claims read; `status` is "not yet judged" until a
# sensitivity run exists (the claims recomputed with the departure undone or varied), and then
# names it and what it found. An entry may set `judged: {C3: "..."}` for a claim judged alone.
departures:
  - id: stiffness
    name: stiffness × 0.1
    claims: [C1, C2, C3, C4, C5, C7, C8, C14]
    why: >-
      crushed counts: the paper's kn crushes 1.38–2.3 times as many originals (C1, C2, C3, C4,
      C14 count them); it also moves the crushing onset (q0 = 5.5 MPa: 0.09 mm at × 1 against
      0.41 mm at × 0.1, −5.1 se; docs/notebook/study_stiffness.md), which C5, C7 and C8 read
    status: not yet judged
  - id: damping
    name: damping
    claims: [C5, C10, C11, C12, C13]
    why: >-
      none in the bulk, 0.7 on the crushing zone. Heights: Δh moves with the damping (unbreakable −0.00 against +0.60 mm at α = 0.3
      everywhere), which C10 and C11 read; the contact network (C12, C13) and the curves'
      separation (C5) follow the same damping
    status: not yet judged
  - id: d_lim
    name: d_lim 3.2 mm
    claims: [C1, C2, C3, C4]
    why: >-
      nothing crushes twice (C4's "twice" parts are not evaluable); at the paper's 1 mm the
      fragments crush again, which adds to the crush events of every generation that C1 and C2
      count, and the cascades would change the stresses on the originals C3 counts (not measured)
    status: not yet judged
  - id: growth
    name: growth 4.5 ms
    claims: [C5, C6, C9]
    why: >-
      the strength of the weak group: q0 = 3.0 MPa peaks 0.446 at 4.5 ms against 0.516 at
      13.5 ms (+8 se), which C6's first step, C9's envelope and C5's curves read
    status: not yet judged
  - id: rate
    name: rate 200 mm/s
    claims: [C6, C10]
    why: >-
      for q0 = 3.0 MPa only: its peak (0.446 against 0.473 at 100 mm/s, −3.4 se) and its
      height change (+3.6 se) depend on the rate; C6 and C10 read them
    status: not yet judged
  - id: seeds
    name: seeds per group
    claims: all
    why: >-
      three seeds (two for q0 = 3.75, 4.5 and 5.0 MPa): every verdict is a test over them, and
      more seeds can decide an inconclusive part or reverse a narrow one
    status: not yet judged
  - id: validation_box
    name: validation box
    claims: []
    why: a preview no claim reads
    status: not yet judged
  - id: smooth_start
    name: smooth start
    claims: []
    why: >-
      the paper is silent; at 200 mm/s the ramp leaves the first 0.5 mm's crushes unchanged
      (−0.6 se, five seeds a side), so no claim's measure moves
    status: not yet judged
  - id: strength_reading
    name: Weibull strengths (eq. 2 read with the text's spread)
    claims: [C1, C2, C3, C4, C7, C14]
    why: >-
      not a departure but one of the paper's two readings: eq. 2 read literally gives every
      5 mm sphere the strength q0·f(d) (crushing.deterministic), the text's "37 % not broken"
      a Weibull spread (the default); the crushing claims read which particles crush
    status: not yet judged

# isolab's bundled catalog of typical isolator families: a soft silicone, a neoprene and a
# natural-rubber family at three sizes each (5, 10 and 20 kN/m axial, radial 1/1.2 of it).
# Every number is typical — round values of the kind textbooks on elastomer mounts give
# (dynamic-to-static stiffness ratios rising with frequency, loss factors, the effect of
# temperature) — chosen by the isolab developers. They describe no real part: model a
# part you buy with its vendor's curves (isolab catalog import-csv).
format: isolab-catalog/1
name: Typical isolator families (isolab)
types:
- name: SI-05 silicone (typical)
  axial_n_per_m: 5000.0
  axial_to_radial: 1.2
  axial_axis: q
  dynamic:
    reference_temperature_c: 23.0
    table:
    - frequency_hz: 1.0
      stiffness_ratio: 1.1
      loss_factor: 0.08
    - frequency_hz: 10.0
      stiffness_ratio: 1.15
      loss_factor: 0.09
    - frequency_hz: 100.0
      stiffness_ratio: 1.22
      loss_factor: 0.1
    - frequency_hz: 1000.0
      stiffness_ratio: 1.3
      loss_factor: 0.12
  temperature_shift:
    table: [[-55.0, 0.8], [23.0, 0.0], [150.0, -0.6]]
  static_factor: [[-55.0, 1.3], [23.0, 1.0], [150.0, 0.95]]
  rating:
    axial_axis: q
    axial_load_n: [2.5, 20.0]
    radial_load_n: 8.0
    max_deflection_mm: [5.0, 5.0]
    temperature_c: [-55.0, 150.0]
  note: 'soft silicone family (typical): stiffness nearly independent of temperature; isolab''s own round
    numbers, not a vendor''s data'
- name: SI-10 silicone (typical)
  axial_n_per_m: 10000.0
  axial_to_radial: 1.2
  axial_axis: q
  dynamic:
    reference_temperature_c: 23.0
    table:
    - frequency_hz: 1.0
      stiffness_ratio: 1.1
      loss_factor: 0.08
    - frequency_hz: 10.0
      stiffness_ratio: 1.15
      loss_factor: 0.09
    - frequency_hz: 100.0
      stiffness_ratio: 1.22
      loss_factor: 0.1
    - frequency_hz: 1000.0
      stiffness_ratio: 1.3
      loss_factor: 0.12
  temperature_shift:
    table: [[-55.0, 0.8], [23.0, 0.0], [150.0, -0.6]]
  static_factor: [[-55.0, 1.3], [23.0, 1.0], [150.0, 0.95]]
  rating:
    axial_axis: q
    axial_load_n: [5.0, 40.0]
    radial_load_n: 16.0
    max_deflection_mm: [6.0, 6.0]
    temperature_c: [-55.0, 150.0]
  note: 'soft silicone family (typical): stiffness nearly independent of temperature; isolab''s own round
    numbers, not a vendor''s data'
- name: SI-20 silicone (typical)
  axial_n_per_m: 20000.0
  axial_to_radial: 1.2
  axial_axis: q
  dynamic:
    reference_temperature_c: 23.0
    table:
    - frequency_hz: 1.0
      stiffness_ratio: 1.1
      loss_factor: 0.08
    - frequency_hz: 10.0
      stiffness_ratio: 1.15
      loss_factor: 0.09
    - frequency_hz: 100.0
      stiffness_ratio: 1.22
      loss_factor: 0.1
    - frequency_hz: 1000.0
      stiffness_ratio: 1.3
      loss_factor: 0.12
  temperature_shift:
    table: [[-55.0, 0.8], [23.0, 0.0], [150.0, -0.6]]
  static_factor: [[-55.0, 1.3], [23.0, 1.0], [150.0, 0.95]]
  rating:
    axial_axis: q
    axial_load_n: [10.0, 80.0]
    radial_load_n: 32.0
    max_deflection_mm: [8.0, 8.0]
    temperature_c: [-55.0, 150.0]
  note: 'soft silicone family (typical): stiffness nearly independent of temperature; isolab''s own round
    numbers, not a vendor''s data'
- name: NE-05 neoprene (typical)
  axial_n_per_m: 5000.0
  axial_to_radial: 1.2
  axial_axis: q
  dynamic:
    reference_temperature_c: 23.0
    table:
    - frequency_hz: 1.0
      stiffness_ratio: 1.2
      loss_factor: 0.1
    - frequency_hz: 10.0
      stiffness_ratio: 1.35
      loss_factor: 0.12
    - frequency_hz: 100.0
      stiffness_ratio: 1.55
      loss_factor: 0.15
    - frequency_hz: 1000.0
      stiffness_ratio: 1.8
      loss_factor: 0.18
  temperature_shift:
    table: [[-40.0, 2.5], [23.0, 0.0], [71.0, -1.1]]
  static_factor: [[-40.0, 2.0], [23.0, 1.0], [71.0, 0.9]]
  rating:
    axial_axis: q
    axial_load_n: [2.5, 20.0]
    radial_load_n: 8.0
    max_deflection_mm: [5.0, 5.0]
    temperature_c: [-54.0, 85.0]
  note: 'neoprene family (typical): stiffer and more damped when cold; isolab''s own round numbers, not
    a vendor''s data'
- name: NE-10 neoprene (typical)
  axial_n_per_m: 10000.0
  axial_to_radial: 1.2
  axial_axis: q
  dynamic:
    reference_temperature_c: 23.0
    table:
    - frequency_hz: 1.0
      stiffness_ratio: 1.2
      loss_factor: 0.1
    - frequency_hz: 10.0
      stiffness_ratio: 1.35
      loss_factor: 0.12
    - frequency_hz: 100.0
      stiffness_ratio: 1.55
      loss_factor: 0.15
    - frequency_hz: 1000.0
      stiffness_ratio: 1.8
      loss_factor: 0.18
  temperature_shift:
    table: [[-40.0, 2.5], [23.0, 0.0], [71.0, -1.1]]
  static_factor: [[-40.0, 2.0], [23.0, 1.0], [71.0, 0.9]]
  rating:
    axial_axis: q
    axial_load_n: [5.0, 40.0]
    radial_load_n: 16.0
    max_deflection_mm: [6.0, 6.0]
    temperature_c: [-54.0, 85.0]
  note: 'neoprene family (typical): stiffer and more damped when cold; isolab''s own round numbers, not
    a vendor''s data'
- name: NE-20 neoprene (typical)
  axial_n_per_m: 20000.0
  axial_to_radial: 1.2
  axial_axis: q
  dynamic:
    reference_temperature_c: 23.0
    table:
    - frequency_hz: 1.0
      stiffness_ratio: 1.2
      loss_factor: 0.1
    - frequency_hz: 10.0
      stiffness_ratio: 1.35
      loss_factor: 0.12
    - frequency_hz: 100.0
      stiffness_ratio: 1.55
      loss_factor: 0.15
    - frequency_hz: 1000.0
      stiffness_ratio: 1.8
      loss_factor: 0.18
  temperature_shift:
    table: [[-40.0, 2.5], [23.0, 0.0], [71.0, -1.1]]
  static_factor: [[-40.0, 2.0], [23.0, 1.0], [71.0, 0.9]]
  rating:
    axial_axis: q
    axial_load_n: [10.0, 80.0]
    radial_load_n: 32.0
    max_deflection_mm: [8.0, 8.0]
    temperature_c: [-54.0, 85.0]
  note: 'neoprene family (typical): stiffer and more damped when cold; isolab''s own round numbers, not
    a vendor''s data'
- name: NR-05 natural rubber (typical)
  axial_n_per_m: 5000.0
  axial_to_radial: 1.2
  axial_axis: q
  dynamic:
    reference_temperature_c: 23.0
    table:
    - frequency_hz: 1.0
      stiffness_ratio: 1.1
      loss_factor: 0.05
    - frequency_hz: 10.0
      stiffness_ratio: 1.18
      loss_factor: 0.06
    - frequency_hz: 100.0
      stiffness_ratio: 1.28
      loss_factor: 0.07
    - frequency_hz: 1000.0
      stiffness_ratio: 1.4
      loss_factor: 0.08
  temperature_shift:
    table: [[-40.0, 1.8], [23.0, 0.0], [70.0, -0.8]]
  static_factor: [[-40.0, 1.6], [23.0, 1.0], [70.0, 0.92]]
  rating:
    axial_axis: q
    axial_load_n: [2.5, 20.0]
    radial_load_n: 8.0
    max_deflection_mm: [5.0, 5.0]
    temperature_c: [-40.0, 70.0]
  note: 'natural-rubber family (typical): low damping, stiffens when cold; isolab''s own round numbers,
    not a vendor''s data'
- name: NR-10 natural rubber (typical)
  axial_n_per_m: 10000.0
  axial_to_radial: 1.2
  axial_axis: q
  dynamic:
    reference_temperature_c: 23.0
    table:
    - frequency_hz: 1.0
      stiffness_ratio: 1.1
      loss_factor: 0.05
    - frequency_hz: 10.0
      stiffness_ratio: 1.18
      loss_factor: 0.06
    - frequency_hz: 100.0
      stiffness_ratio: 1.28
      loss_factor: 0.07
    - frequency_hz: 1000.0
      stiffness_ratio: 1.4
      loss_factor: 0.08
  temperature_shift:
    table: [[-40.0, 1.8], [23.0, 0.0], [70.0, -0.8]]
  static_factor: [[-40.0, 1.6], [23.0, 1.0], [70.0, 0.92]]
  rating:
    axial_axis: q
    axial_load_n: [5.0, 40.0]
    radial_load_n: 16.0
    max_deflection_mm: [6.0, 6.0]
    temperature_c: [-40.0, 70.0]
  note: 'natural-rubber family (typical): low damping, stiffens when cold; isolab''s own round numbers,
    not a vendor''s data'
- name: NR-20 natural rubber (typical)
  axial_n_per_m: 20000.0
  axial_to_radial: 1.2
  axial_axis: q
  dynamic:
    reference_temperature_c: 23.0
    table:
    - frequency_hz: 1.0
      stiffness_ratio: 1.1
      loss_factor: 0.05
    - frequency_hz: 10.0
      stiffness_ratio: 1.18
      loss_factor: 0.06
    - frequency_hz: 100.0
      stiffness_ratio: 1.28
      loss_factor: 0.07
    - frequency_hz: 1000.0
      stiffness_ratio: 1.4
      loss_factor: 0.08
  temperature_shift:
    table: [[-40.0, 1.8], [23.0, 0.0], [70.0, -0.8]]
  static_factor: [[-40.0, 1.6], [23.0, 1.0], [70.0, 0.92]]
  rating:
    axial_axis: q
    axial_load_n: [10.0, 80.0]
    radial_load_n: 32.0
    max_deflection_mm: [8.0, 8.0]
    temperature_c: [-40.0, 70.0]
  note: 'natural-rubber family (typical): low damping, stiffens when cold; isolab''s own round numbers,
    not a vendor''s data'

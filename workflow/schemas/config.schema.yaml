$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  Configuration of the handrim workflow. Each stage has its own section; every key has a
  description and a default, so an empty section reproduces the thesis's set-up.
type: object
additionalProperties: false
properties:
  subjects:
    description: Subject identifiers; each is a folder under raw_data_dir.
    type: array
    items: {type: string, pattern: "^[A-Za-z0-9_.-]+$"}
    minItems: 1
    default: [wcB003]
  raw_data_dir:
    description: Folder holding the raw lab files (one sub-folder per subject, plus literature/).
    type: string
    default: raw_data
  results_dir:
    description: Folder where every stage writes its results (generated, git-ignored).
    type: string
    default: results
  torque:
    description: Stage `torque` — maximal data sets and torque-generator fits (SPEC §2).
    type: object
    default: {}
    additionalProperties: false
    properties:
      isokinetic_window_fraction:
        description: Keep isokinetic samples whose |velocity| is at least this fraction of the set velocity.
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.70
      isometric_plateau_fraction:
        description: Isometric plateau = longest run of samples within this fraction of the effort's peak.
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.90
required: [subjects]

# Example GitLab CI pipeline for a robotics team that keeps its surveyed map and its localization software in one
# repository: every change of the map (survey data, store config) or of the software rebuilds the store, runs
# `radiomap check` against the thresholds, and keeps the JUnit report, the summary, the overlays and the survey
# report as artifacts. Copy to .gitlab-ci.yml and adapt the paths under `variables`.
#
# Layout assumed in the team's repository:
#   survey/run0/   the mapping traversal (trajectory_estimate.tum, lidar/, wifi.log)
#   survey/run1/   a second traversal with ground truth, used as the queries (trajectory_gt.tum, lidar/, wifi.log)
#   ci/thresholds.json
image: debian:12

variables:
  SURVEY: survey/run0
  QUERIES: survey/run1
  THRESHOLDS: ci/thresholds.json
  GIT_SUBMODULE_STRATEGY: recursive   # radiomap as a submodule in third_party/radiomap

stages: [build, check, report]

build:
  stage: build
  script:
    - cd third_party/radiomap && make build && cd -
    - cp third_party/radiomap/build/tools/radiomap radiomap
  artifacts:
    paths: [radiomap]
    expire_in: 1 week

relocalization-check:
  stage: check
  needs: [build]
  rules:
    # Run on every change of the map data or of the software, and on merge requests.
    - if: $CI_PIPELINE_SOURCE == "merge_request_event"
    - changes: [survey/**/*, ci/**/*, src/**/*, third_party/**/*, config/**/*]
  script:
    - bash third_party/radiomap/scripts/install-deps.sh   # runtime libraries (Debian packages)
    - ./radiomap build --trajectory $SURVEY/trajectory_estimate.tum --scans $SURVEY/lidar
        --wifi $SURVEY/wifi.log --out map.store
    - ./radiomap check map.store --queries $QUERIES --thresholds $THRESHOLDS --out check/
  artifacts:
    when: always                      # keep the evidence when the gate fails, too
    expire_in: 30 days
    paths: [check/, map.store/manifest.json]
    reports:
      junit: check/junit.xml          # thresholds and queries show up in the merge request's test tab

survey-report:
  stage: report
  needs: [build, relocalization-check]
  when: always
  script:
    - bash third_party/radiomap/scripts/install-deps.sh
    - ./radiomap build --trajectory $SURVEY/trajectory_estimate.tum --scans $SURVEY/lidar
        --wifi $SURVEY/wifi.log --out map.store
    - ./radiomap report map.store --eval check/eval/eval.json --out report/
  artifacts:
    when: always
    expire_in: 90 days
    expose_as: survey report
    paths: [report/]

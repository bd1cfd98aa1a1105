# Example GitHub Actions workflow (copy to .github/workflows/radiomap-check.yml): on every push or pull request
# that changes the map data or the software, rebuild the store, run `radiomap check` against the thresholds,
# publish the JUnit results, and keep the check folder and the survey report as artifacts.
name: radiomap check

on:
  push:
    paths: ["survey/**", "ci/**", "src/**", "third_party/**", "config/**"]
  pull_request:
    paths: ["survey/**", "ci/**", "src/**", "third_party/**", "config/**"]

jobs:
  relocalization:
    runs-on: ubuntu-latest
    container: debian:12
    env:
      SURVEY: survey/run0
      QUERIES: survey/run1
      THRESHOLDS: ci/thresholds.json
    steps:
      - name: Check out (with radiomap as a submodule)
        run: |
          apt-get update && apt-get install -y git ca-certificates
          git config --global --add safe.directory "$GITHUB_WORKSPACE"
      - uses: actions/checkout@v4
        with:
          submodules: recursive
      - name: Build radiomap
        run: make -C third_party/radiomap build
      - name: Build the map store
        run: >
          third_party/radiomap/build/tools/radiomap build --trajectory $SURVEY/trajectory_estimate.tum
          --scans $SURVEY/lidar --wifi $SURVEY/wifi.log --out map.store
      - name: Relocalization check (the gate)
        run: >
          third_party/radiomap/build/tools/radiomap check map.store --queries $QUERIES
          --thresholds $THRESHOLDS --out check
      - name: Survey report
        if: always()
        run: >
          third_party/radiomap/build/tools/radiomap report map.store --eval check/eval/eval.json --out report
      - name: Keep the artifacts
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: radiomap-check
          path: |
            check/
            report/
            map.store/manifest.json
          retention-days: 30
      - name: Publish the JUnit results
        if: always()
        uses: mikepenz/action-junit-report@v4
        with:
          report_paths: check/junit.xml

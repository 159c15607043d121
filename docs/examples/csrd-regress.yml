# Example GitHub Actions workflow: keep your registration method from getting worse on
# a fixed csrd benchmark. Copy to .github/workflows/ in your repository and adapt the
# "run my method" step. Runs on a Debian 12 container (csrd's dependency source).
name: csrd regression
on: [push, pull_request]
jobs:
  csrd:
    runs-on: ubuntu-latest
    container: debian:12
    steps:
      - uses: actions/checkout@v4
      - name: Install git
        run: apt-get update -qq && apt-get install -y -qq git ca-certificates
      - name: Build csrd (installs its Debian packages)
        run: |
          git clone --depth 1 https://example.org/csrd.git /opt/csrd   # your csrd mirror
          /opt/csrd/scripts/setup.sh
      - name: Dataset and detections of the benchmark (cached stages)
        run: |
          /opt/csrd/build/csrd bench --preset csrd2 --set splits.train=0 --set splits.test=40 \
            --set image.width=512 --set image.height=384 --set image.samples_per_pixel=1 \
            --methods bevsee --out out/bench
      - name: Run my method on them
        run: |
          # bench.json names the dataset folder and the detections file to use.
          python3 my_method.py --bench out/bench/bench.json --out out/my_pred.json
      - name: Regression check (exit 1 = a metric got worse beyond its tolerance)
        run: /opt/csrd/build/csrd regress --baseline ci/my_baseline.json --out out/regress
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: csrd-report
          path: out/regress

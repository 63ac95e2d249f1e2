"""spacehil's report: the paper's figures 8-17 and one HTML page from a run and its validation.

Run with Debian's /usr/bin/python3 (matplotlib, numpy, scipy, h5py from apt):
    PYTHONPATH=python /usr/bin/python3 -m spacehil_report --log RUN.h5 \
        --validation RUN.validation.h5 --out DIR
"""

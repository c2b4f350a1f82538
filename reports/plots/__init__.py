"""The report's figures, one module per area (campaign, climate, data, decide, extremes, fleet,
gantt, gonogo, persistence, regional, scatter, synth, tide, verify): each renders a result into
a matplotlib figure and computes nothing of its own. Import names from the module that defines
them."""

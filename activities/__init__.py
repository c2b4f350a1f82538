"""activities: activity networks simulated against metocean series for every start date (RP-H103 8.5.3)."""

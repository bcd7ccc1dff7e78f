"""Analysis: functions of logs and of linear models; nothing here flies.

Metrics of a log, the comparison of two, the theorem's assumptions, the linear loop margins
and the STL requirements.
"""

name: r
"wheel\ncount": 4

tg = Create TextGrid: 0, 2.5, "words phones", ""
Insert boundary: 1, 0.31
Insert boundary: 1, 0.72
Insert boundary: 1, 1.105
Insert boundary: 1, 1.9
Set interval text: 1, 2, "hello"
Set interval text: 1, 3, "there"
Set interval text: 1, 4, "say ""hi"""
Insert boundary: 2, 0.31
Insert boundary: 2, 0.42
Insert boundary: 2, 0.55
Set interval text: 2, 2, "HH"
Set interval text: 2, 3, "AH"
Set interval text: 2, 4, "L"
Save as text file: "long.TextGrid"
Save as short text file: "short.TextGrid"
Set interval text: 1, 3, "café"
Save as text file: "utf16.TextGrid"
